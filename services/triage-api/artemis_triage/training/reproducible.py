"""What makes ``make train`` reproduce across machines, and the record of what a build ran on.

Why this exists (``reports/triage/REPRODUCIBILITY.md``): the CPU wheel of torch 2.13.0 carries
Intel MKL (statically linked into ``libtorch_cpu.so``), and MKL chooses its single-precision GEMM
kernels by CPU **vendor** before ISA: on a GenuineIntel CPU with AVX-512 it runs its ``avx512``
kernels, on an AMD CPU its generic ``def`` kernels (``mkl_blas_def_sgemm_kernel_0_zen``), whatever
the AMD CPU supports; ``MKL_ENABLE_INSTRUCTIONS`` and ``ATEN_CPU_CAPABILITY`` do not change that
choice. The two kernel sets sum the 256-row weight gradients of the MLPs in a different order, the
last-bit differences grow over a few thousand Adamax steps, and early stopping then picks other
checkpoints: model 1.2.0 (built on a CPU where MKL ran its ``avx512`` kernels) came out different
on an AMD EPYC, although every seed and every package was the same.

``use_isa_dispatch`` makes MKL choose by ISA alone: it marks MKL's cached "is this an Intel CPU"
answer true before MKL first looks, so an AMD CPU with AVX-512 runs the same ``avx512`` kernels as
an Intel one (checked: model 1.2.0's weights bit for bit on an AMD EPYC). It must run before MKL's
first call in the process (``mlp`` calls it at import, before any tensor maths; the fold workers
import ``mlp`` too). Set ``ARTEMIS_MKL_VENDOR_DISPATCH=1`` to leave MKL's own choice (then builds
on AMD and Intel CPUs differ). Machines without AVX-512 get MKL's ``avx2`` kernels and do not
reproduce an AVX-512 build.

The scikit-learn side has the same kind of cause: SMOTE's neighbour search and the baselines run
on OpenBLAS (numpy's and scipy's), whose kernels are chosen when the library loads, by CPU or by
``OPENBLAS_CORETYPE``. This workplace sets ``OPENBLAS_CORETYPE=Haswell`` on some CPUs (an older
OpenBLAS misbehaves on them), and 1.2.0's SMOTE rows were those of the ``SkylakeX`` kernels.
``blas_environment`` is what ``python -m artemis_triage.training`` re-executes itself with on a CPU
with AVX-512: ``OPENBLAS_CORETYPE=SkylakeX`` (those kernels need AVX-512F/BW/DQ/VL only). Those
results also depend on how many CPUs the process may use (scikit-learn caps its OpenMP threads at
the CPU affinity): 1.2.0 had 2, as every machine of this kind; under ``taskset -c 1`` the
SMOTE-based baselines (not the shipped model) come out different.

``build_environment`` is what a build records (``model.json`` ``training.build_environment`` and
the run store): package versions, CPU, torch's ATen capability, MKL's code path, and a GEMM
fingerprint, a digest of a few fixed products of the shapes the MLPs train with, which differs
between the MKL kernel sets: two builds whose fingerprints and versions differ cannot be expected
to agree bit for bit.
"""

import ctypes
import hashlib
import os
import platform
import sys
from importlib import metadata
from pathlib import Path
from typing import Any

import torch

OPT_OUT = "ARTEMIS_MKL_VENDOR_DISPATCH"
# mkl_serv_cpu_detect's answer; 7 is the AVX-512 (Skylake-X and later) code path, 0 the generic one.
MKL_CPU_TYPES = {0: "generic (def)", 7: "avx512"}
PACKAGES = (
    "torch",
    "numpy",
    "scikit-learn",
    "scipy",
    "pandas",
    "pyarrow",
    "imbalanced-learn",
    "threadpoolctl",
    "onnx",
    "onnxscript",
    "pyreadstat",
)
_state: dict[str, Any] = {}


def _mkl() -> ctypes.CDLL | None:
    path = Path(torch.__file__).parent / "lib" / "libtorch_cpu.so"
    try:
        return ctypes.CDLL(str(path), mode=os.RTLD_NOLOAD | os.RTLD_LAZY)
    except OSError:
        return None


def _mkl_cpu_type(lib: ctypes.CDLL, detect: bool) -> int:
    """MKL's code path: cached value only (-1 = not chosen yet), or detect it now."""
    if detect:
        fn = lib.mkl_serv_cpu_detect
        fn.restype = ctypes.c_int
        return int(fn())
    get = lib.mkl_serv_get_cpu_type
    get.argtypes, get.restype = [ctypes.c_int], ctypes.c_int
    return int(get(0))


def use_isa_dispatch() -> dict[str, Any]:
    """Let MKL choose its kernels by ISA, not by CPU vendor (see the module docstring); idempotent.

    Returns (and keeps for ``build_environment``) what was done. Raises nothing: on another torch
    build whose code does not look as expected, MKL is left alone and the record says so."""
    if _state:
        return _state
    lib = _mkl()
    if os.environ.get(OPT_OUT) == "1":
        _state["mkl_dispatch"] = f"MKL's own (by vendor; {OPT_OUT}=1)"
    elif lib is None or not hasattr(lib, "mkl_serv_intel_cpu_true"):
        _state["mkl_dispatch"] = "MKL's own (no MKL found in torch)"
    elif _mkl_cpu_type(lib, detect=False) >= 0:
        _state["mkl_dispatch"] = "MKL's own (MKL had chosen its path before use_isa_dispatch ran)"
    else:
        # mkl_serv_intel_cpu_true: `mov cached(%rip), %eax; test; js detect; ret`. Its cache holds
        # -1 until the first call; 1 makes MKL's dispatcher treat the CPU as Intel and go by the
        # CPU's feature bits (it checks them itself before using any instruction set).
        fn = ctypes.cast(lib.mkl_serv_intel_cpu_true, ctypes.c_void_p).value
        assert fn is not None
        code = ctypes.string_at(fn, 6)
        if code[:2] != b"\x8b\x05":
            _state["mkl_dispatch"] = f"MKL's own (unexpected code {code.hex()} in this MKL)"
        else:
            cached = ctypes.c_int32.from_address(fn + 6 + int.from_bytes(code[2:6], "little", signed=True))
            if cached.value < 0:
                cached.value = 1
            _state["mkl_dispatch"] = "by ISA (artemis_triage.training.reproducible)"
    if lib is not None and hasattr(lib, "mkl_serv_cpu_detect"):
        kind = _mkl_cpu_type(lib, detect=True)
        _state["mkl_cpu_type"] = f"{kind} ({MKL_CPU_TYPES.get(kind, 'see MKL')})"
    return _state


def _avx512_core(flags: list[str]) -> bool:
    return {"avx512f", "avx512bw", "avx512dq", "avx512vl"} <= set(flags)


def blas_environment(environ: dict[str, str], cpu_flags: list[str]) -> dict[str, str] | None:
    """The environment to re-execute training with, or None when ``environ`` is already it.

    On an AVX-512 CPU: OpenBLAS's SkylakeX kernels, whatever the machine set (see the module
    docstring); ``ARTEMIS_MKL_VENDOR_DISPATCH=1`` (the old behaviour) leaves the environment alone."""
    if environ.get(OPT_OUT) == "1" or not _avx512_core(cpu_flags):
        return None
    if environ.get("OPENBLAS_CORETYPE") == "SkylakeX":
        return None
    return {**environ, "OPENBLAS_CORETYPE": "SkylakeX"}


def cpu_flags() -> list[str]:
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("flags"):
                return line.partition(":")[2].split()
    except OSError:
        pass
    return []


def gemm_fingerprint() -> str:
    """Digest of fixed float32 products (one thread) of the MLP's training shapes, K = 256 rows
    among them: it tells MKL's kernel sets apart (see the module docstring)."""
    threads = torch.get_num_threads()
    torch.set_num_threads(1)
    try:
        g = torch.Generator().manual_seed(0)
        digest = hashlib.sha256()
        for m, k, n in ((256, 79, 50), (50, 256, 79), (50, 256, 50), (256, 50, 5), (64, 1024, 64)):
            a, b = torch.randn(m, k, generator=g), torch.randn(k, n, generator=g)
            digest.update((a @ b).numpy().tobytes())
        return digest.hexdigest()[:16]
    finally:
        torch.set_num_threads(threads)


def _cpu() -> dict[str, Any]:
    info: dict[str, str] = {}
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            key, _, value = line.partition(":")
            key = key.strip()
            if key in ("vendor_id", "model name", "cpu family", "model", "flags") and key not in info:
                info[key] = value.strip()
    except OSError:
        pass
    flags = info.pop("flags", "").split()
    return {
        "machine": platform.machine(),
        "vendor": info.get("vendor_id"),
        "model_name": info.get("model name"),
        "family_model": f"{info.get('cpu family')}/{info.get('model')}",
        "avx512f": "avx512f" in flags,
        "avx2": "avx2" in flags,
        "cores": os.cpu_count(),
    }


def _blas() -> list[dict[str, Any]]:
    """numpy's, scipy's and scikit-learn's thread pools: library, kernels, threads; sorted, because
    threadpoolctl lists them in load order, which varies between runs and would churn model.json."""
    import numpy  # noqa: F401  (loaded, so threadpoolctl sees their pools)
    import scipy.linalg  # noqa: F401
    import sklearn.neighbors  # noqa: F401
    from threadpoolctl import threadpool_info

    pools = [
        {
            "api": pool.get("internal_api"),
            "library": Path(str(pool.get("filepath"))).name,
            "version": pool.get("version"),
            "kernels": pool.get("architecture"),
            "threads": pool.get("num_threads"),
        }
        for pool in threadpool_info()
    ]
    return sorted(pools, key=lambda pool: (str(pool["api"]), str(pool["library"])))


def _sklearn_threads() -> int:
    """The threads scikit-learn's OpenMP loops (SMOTE's neighbour search) run with in this process:
    capped by the CPU affinity, and by torch.set_num_threads when torch's OpenMP runtime loaded
    first (import order: make train imports scikit-learn first)."""
    from sklearn.utils._openmp_helpers import _openmp_effective_n_threads

    return int(_openmp_effective_n_threads())


def build_environment() -> dict[str, Any]:
    """What this process trains with: enough to tell whether two builds can agree bit for bit."""
    versions: dict[str, str | None] = {}
    for name in PACKAGES:
        try:
            versions[name] = metadata.version(name)
        except metadata.PackageNotFoundError:
            versions[name] = None
    return {
        "python": sys.version.split()[0],
        "packages": versions,
        "cpu": _cpu(),
        "torch_cpu_capability": torch.backends.cpu.get_cpu_capability(),
        "torch_threads": torch.get_num_threads(),
        "cpus_available": len(os.sched_getaffinity(0)),
        "blas": _blas(),
        "sklearn_openmp_threads": _sklearn_threads(),
        **use_isa_dispatch(),
        "gemm_fingerprint": gemm_fingerprint(),
        "env": {
            key: os.environ[key]
            for key in sorted(os.environ)
            if key.startswith(("MKL_", "OMP_", "OPENBLAS_", "ATEN_", "ONEDNN_", OPT_OUT))
        },
    }
