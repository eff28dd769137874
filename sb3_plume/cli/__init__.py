"""The ``sb3_plume`` command line."""
