"""make train's numerics do not depend on the CPU vendor: MKL picks its GEMM kernels by ISA, and a
build records what it ran on (reports/triage/REPRODUCIBILITY.md)."""

import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

from artemis_triage.training import mlp, reproducible

HAS_AVX512 = "avx512f" in Path("/proc/cpuinfo").read_text() if Path("/proc/cpuinfo").exists() else False


def _fresh_process(env: dict[str, str]) -> dict[str, object]:
    """build_environment() in a new interpreter: MKL chooses its path once per process."""
    code = "import json; from artemis_triage.training import mlp, reproducible; "
    code += "print(json.dumps(reproducible.build_environment()))"
    out = subprocess.run(
        [sys.executable, "-c", code], env={**os.environ, **env}, capture_output=True, text=True, check=True
    )
    record: dict[str, object] = json.loads(out.stdout.strip().splitlines()[-1])
    return record


def test_training_records_what_it_ran_with() -> None:
    assert mlp.N_LEVELS == 5  # importing mlp is what applies the dispatch
    env = reproducible.build_environment()
    assert env["packages"]["torch"].startswith("2.13.0")
    assert env["cpu"]["machine"] and env["torch_cpu_capability"]
    assert "mkl_dispatch" in env and "mkl_cpu_type" in env
    assert env["gemm_fingerprint"] == reproducible.gemm_fingerprint()  # deterministic in a process
    json.dumps(env)  # fits model.json as it is


def test_thread_pools_are_listed_in_a_fixed_order() -> None:
    """threadpoolctl lists pools in load order; model.json must not change with it."""
    pools = reproducible.build_environment()["blas"]
    keys = [(str(pool["api"]), str(pool["library"])) for pool in pools]
    assert pools and keys == sorted(keys)


@pytest.mark.skipif(not HAS_AVX512, reason="the AVX-512 kernels need an AVX-512 CPU")
def test_mkl_runs_its_avx512_kernels_whatever_the_vendor() -> None:
    chosen = _fresh_process({})
    # 7 = MKL's avx512 path (what 1.2.0 was built on); newer Intel CPUs may get a later one (> 7)
    assert int(str(chosen["mkl_cpu_type"]).split()[0]) >= 7
    assert str(chosen["mkl_dispatch"]).startswith("by ISA")
    # What make train ran before (MKL's choice by vendor): the same kernels only on an Intel CPU.
    own = _fresh_process({reproducible.OPT_OUT: "1"})
    assert str(own["mkl_dispatch"]).startswith("MKL's own")
    if chosen["cpu"]["vendor"] == "GenuineIntel":  # type: ignore[index]
        assert own["gemm_fingerprint"] == chosen["gemm_fingerprint"]
    else:
        assert own["mkl_cpu_type"] != chosen["mkl_cpu_type"]


def test_training_reexecutes_with_the_skylakex_blas_kernels_on_avx512_cpus() -> None:
    avx512 = ["fma", "avx2", "avx512f", "avx512bw", "avx512dq", "avx512vl"]
    env = reproducible.blas_environment({"OPENBLAS_CORETYPE": "Haswell", "PATH": "/bin"}, avx512)
    assert env == {"OPENBLAS_CORETYPE": "SkylakeX", "PATH": "/bin"}
    assert reproducible.blas_environment({"OPENBLAS_CORETYPE": "SkylakeX"}, avx512) is None  # once
    assert reproducible.blas_environment({}, ["fma", "avx2"]) is None  # no AVX-512: left alone
    assert reproducible.blas_environment({reproducible.OPT_OUT: "1"}, avx512) is None
