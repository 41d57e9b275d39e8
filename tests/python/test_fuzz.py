"""Bounded fuzzing of the loaders (issue 8): no crash, no hang, only the documented errors.

Two parts, both seeded so CI sees the same inputs every run:

* every target of fuzz/fuzz_loaders.py (scene dicts and files, query sets, suites, shards,
  manifests, URDF, sampler files) gets a fixed number of inputs from a small structure-aware
  mutator here, in this process (fast, no start-up cost);
* the coverage-guided fuzzer (atheris, libFuzzer underneath; in the test extras) runs two targets
  for a fixed number of iterations in a subprocess, so a native crash fails the test instead of
  pytest. Without atheris these two skip, except under CI (CI set), where they fail.

Longer runs by hand: fuzz/README.md.
"""

from __future__ import annotations

import importlib.util
import os
import random
import re
import subprocess
import sys
from pathlib import Path

import pytest

FUZZ_DIR = Path(__file__).resolve().parents[2] / "fuzz"
if not (FUZZ_DIR / "fuzz_loaders.py").is_file():
    pytest.skip("fuzz/ is not in this checkout", allow_module_level=True)

# Inputs per target for the in-process run (the file targets pay for a write per input).
ITERATIONS = {"scene": 3000, "urdf": 2000, "scene-file": 1500, "manifest": 1500,
              "query-set": 800, "shard": 800, "suite": 400, "model": 300, "native": 300}
ATHERIS_RUNS = {"scene": 3000, "urdf": 2000}
SEED = 8


@pytest.fixture(scope="module")
def loaders(repo_module):
    return repo_module("fuzz/fuzz_loaders.py")


@pytest.fixture(scope="module")
def corpus(loaders, tmp_path_factory):
    targets = [t for t in ITERATIONS if t != "model" or importlib.util.find_spec("torch")]
    return loaders.write_corpus(tmp_path_factory.mktemp("corpus"), targets)


INTERESTING = [b"0", b"-1", b"1e308", b"-1e309", b"NaN", b"Infinity", b"1" * 30, b"null", b"true",
               b'""', b"[]", b"{}", b"[[[[[[[[", b'"\\ud800"', b"\x00", b"\xff\xfe", b"-0.0",
               b"4294967296", b"1e-320"]


def mutate(rng: random.Random, data: bytes, seeds: list[bytes]) -> bytes:
    """One to four random edits: bit flips, interesting tokens over numbers and brackets,
    deletions, duplications, truncation, splices with another seed."""
    out = bytearray(data)
    for _ in range(rng.randint(1, 4)):
        op = rng.randrange(8)
        n = len(out)
        i = rng.randrange(n) if n else 0
        if op == 0 and n:
            out[i] ^= 1 << rng.randrange(8)
        elif op == 1:  # a number-like token or a bracket replaced by an interesting value
            tokens = [m.span() for m in re.finditer(rb"-?\d[\d.eE+-]*|true|false|null|[\[\]{}]", bytes(out))]
            if tokens:
                a, b = rng.choice(tokens)
                out[a:b] = rng.choice(INTERESTING)
        elif op == 2 and n:
            del out[i:i + rng.randint(1, 64)]
        elif op == 3 and n:
            out[i:i] = out[i:i + rng.randint(1, 64)]
        elif op == 4:
            out = out[:rng.randrange(n + 1)]
        elif op == 5:
            out[i:i] = bytes(rng.randrange(256) for _ in range(rng.randint(1, 8)))
        elif op == 6:
            other = rng.choice(seeds)
            j = rng.randrange(len(other) + 1)
            out = out[:i] + other[j:j + rng.randint(1, 256)]
        elif n:
            out[i] = rng.choice(b"\"'[]{},:0123456789.-eE \n\\<>/=")
    return bytes(out)


@pytest.mark.parametrize("target", list(ITERATIONS))
def test_mutated_inputs_raise_only_value_errors(loaders, corpus, target):
    if target not in corpus:
        pytest.skip(f"{target}: needs torch")
    seeds = [p.read_bytes() for p in sorted(corpus[target].iterdir())]
    fn = loaders.TARGETS[target]
    rng = random.Random(f"{SEED}/{target}")
    loaded = 0
    for k in range(ITERATIONS[target]):
        data = mutate(rng, rng.choice(seeds), seeds)
        try:
            fn(data)
            loaded += 1
        except loaders.ACCEPTED:
            pass
        except Exception as err:  # noqa: BLE001 - any other exception is the finding
            pytest.fail(f"{target}: input {k} raised {type(err).__name__}: {err}\ninput: {data[:2000]!r}")
    for path in sorted(corpus[target].glob("seed-*")):  # the valid seeds load
        fn(path.read_bytes())
    for path in sorted(corpus[target].glob("refused-*")):  # the bad ones are refused cleanly
        with pytest.raises(loaders.ACCEPTED):
            fn(path.read_bytes())
    assert loaded < ITERATIONS[target]  # the mutator does produce bad inputs


@pytest.mark.parametrize("target", list(ATHERIS_RUNS))
def test_coverage_guided_fuzzing(corpus, target, tmp_path):
    if importlib.util.find_spec("atheris") is None:
        if os.environ.get("CI"):
            pytest.fail("atheris is not installed (pip install '.[test]'); CI must run the fuzzer")
        pytest.skip("atheris not installed (pip install '.[test]')")
    work = tmp_path / "corpus"
    work.mkdir()
    for seed in corpus[target].iterdir():
        (work / seed.name).write_bytes(seed.read_bytes())
    env = dict(os.environ, SIMPNET_OMPL_LOG="none")
    cmd = [sys.executable, str(FUZZ_DIR / "fuzz_loaders.py"), target, f"-runs={ATHERIS_RUNS[target]}",
           f"-seed={SEED}", "-timeout=20", "-rss_limit_mb=4096", f"-artifact_prefix={tmp_path}/",
           "-print_final_stats=1", str(work)]
    result = subprocess.run(cmd, capture_output=True, text=True, env=env, timeout=300, cwd=tmp_path)
    tail = "\n".join(result.stderr.splitlines()[-40:])
    assert result.returncode == 0, f"fuzzer found something (rc {result.returncode}):\n{tail}"
    runs = re.search(r"stat::number_of_executed_units:\s*(\d+)", result.stderr)
    assert runs and int(runs.group(1)) >= ATHERIS_RUNS[target], tail
