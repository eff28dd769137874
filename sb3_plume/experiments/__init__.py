"""Experiments: evaluation protocol, curricula, tables and plots built on the env and the algorithms."""
