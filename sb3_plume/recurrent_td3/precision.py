"""Mixed precision of RecurrentTD3's update: which passes run under autocast, in which dtype, decided per machine."""

from __future__ import annotations

import contextlib
import functools
import warnings

import torch as th

#: The dtypes ``autocast`` may name; "auto" is bf16 where the device computes it natively (see native_bfloat16).
AUTOCAST_DTYPES: dict[str, th.dtype | None] = {"bfloat16": th.bfloat16, "float16": th.float16, "auto": None}
#: The suffix that puts the MLP heads of the update under autocast too.
HEADS = "+heads"
#: Every accepted ``autocast`` value, for error messages.
AUTOCAST_CHOICES = [None, *AUTOCAST_DTYPES, *(name + HEADS for name in AUTOCAST_DTYPES)]


@functools.cache
def _native_bfloat16(device_type: str) -> bool:
    if device_type == "cuda":
        return bool(th.cuda.is_available() and th.cuda.is_bf16_supported())
    if device_type == "cpu":
        cpu = getattr(th, "cpu", None)
        checks = [getattr(cpu, name, None) for name in ("_is_amx_tile_supported", "_is_avx512_bf16_supported")]
        return any(bool(check()) for check in checks if check is not None)
    return False


def native_bfloat16(device: th.device | str) -> bool:
    """Whether ``device`` computes bf16 natively: a CUDA GPU that supports it, or a CPU with AMX or AVX-512-BF16.

    Elsewhere (e.g. an AVX2-only CPU) torch emulates bf16, and a bf16 LSTM update runs several times slower than
    fp32 (6.75x for a DAgger fitting step on a 2-core AVX2 EPYC, ``results/benchmarks.md``), where native bf16
    halves it.
    """
    return _native_bfloat16(th.device(device).type)


def resolve_autocast_dtype(requested: str | None, device: th.device | str) -> str | None:
    """The autocast dtype an update uses: ``"auto"`` is ``"bfloat16"`` where :func:`native_bfloat16`, else None."""
    if requested == "auto":
        return "bfloat16" if native_bfloat16(device) else None
    return requested


def parse_autocast(autocast: str | None) -> tuple[str | None, bool]:
    """``autocast`` -> (dtype name or None, whether the heads run under autocast); ``ValueError`` if unknown."""
    if autocast is None:
        return None, False
    name = autocast.removesuffix(HEADS) if isinstance(autocast, str) else None
    if name not in AUTOCAST_DTYPES:
        raise ValueError(f"autocast={autocast!r} must be one of {AUTOCAST_CHOICES}")
    return name, autocast.endswith(HEADS)


class UpdatePrecision:
    """The autocast contexts of one model's update, from its ``autocast`` keyword.

    The recurrent passes (the bulk of an update's cost) run under :meth:`rnn`; the MLP heads under :meth:`heads`,
    which autocasts only with the ``+heads`` suffix (callers cast the heads' outputs back to fp32 before targets
    and losses). Master weights, optimizer states, targets, losses and acting stay fp32.

    :param autocast: See ``RecurrentTD3``'s ``autocast``
    :param device: The device the update runs on
    """

    def __init__(self, autocast: str | None, device: th.device | str):
        self.autocast = autocast
        self.dtype_name, self.autocast_heads = parse_autocast(autocast)
        self.device = th.device(device)
        self._device_checked = False
        # "auto" is resolved on the machine that builds the model, so a loaded model decides afresh.
        resolved = resolve_autocast_dtype(self.dtype_name, self.device)
        self.dtype = None if resolved is None else AUTOCAST_DTYPES[resolved]
        # fp16 gradients underflow without loss scaling; bf16 has fp32's range and needs none.
        self.grad_scaler = th.amp.GradScaler("cuda") if self.dtype_name == "float16" else None

    def check_device(self) -> None:
        """Before the first update (not at construction, so that a model trained elsewhere loads anywhere to act):
        fp16 needs CUDA, and bf16 where the device emulates it is slower than fp32."""
        if self._device_checked:
            return
        if self.dtype_name == "float16" and self.device.type != "cuda":
            raise ValueError(f"autocast={self.autocast!r} needs a CUDA device to train (device={self.device}); use "
                             "'bfloat16' or 'auto' on CPU")
        if self.dtype_name == "bfloat16" and not native_bfloat16(self.device):
            warnings.warn(f"autocast={self.autocast!r} on {self.device}, which has no native bf16 (a CPU without AMX "
                          "or AVX-512-BF16, or a GPU without bf16): torch emulates it and updates run several times "
                          "slower than fp32; use autocast='auto' or None", UserWarning, stacklevel=3)
        self._device_checked = True

    def rnn(self) -> contextlib.AbstractContextManager:
        """Autocast for the recurrent passes, or nothing."""
        if self.dtype is None:
            return contextlib.nullcontext()
        return th.autocast(device_type=self.device.type, dtype=self.dtype)

    def heads(self) -> contextlib.AbstractContextManager:
        """Autocast for the MLP heads with ``+heads``, else nothing."""
        return self.rnn() if self.autocast_heads else contextlib.nullcontext()

    @property
    def fp32_memory(self) -> bool:
        """Whether the recurrent passes return fp32: only for fp32 heads (autocast heads read them as they are)."""
        return not self.autocast_heads

    def step(self, optimizer: th.optim.Optimizer, module: th.nn.Module, loss: th.Tensor,
             max_grad_norm: float | None) -> float:
        """One optimizer step on ``loss`` with gradient-norm clipping (``None``: none), through the fp16 gradient
        scaler where there is one; returns the gradient norm before clipping."""
        optimizer.zero_grad()
        max_norm = float("inf") if max_grad_norm is None else max_grad_norm
        if self.grad_scaler is None:
            loss.backward()
            grad_norm = th.nn.utils.clip_grad_norm_(module.parameters(), max_norm)
            optimizer.step()
        else:
            self.grad_scaler.scale(loss).backward()
            self.grad_scaler.unscale_(optimizer)
            grad_norm = th.nn.utils.clip_grad_norm_(module.parameters(), max_norm)
            self.grad_scaler.step(optimizer)  # skipped when the scaled gradients overflowed
        return float(grad_norm)

    def end_update(self) -> None:
        """After each update's steps: the fp16 scaler adapts its scale to whether they overflowed."""
        if self.grad_scaler is not None:
            self.grad_scaler.update()
