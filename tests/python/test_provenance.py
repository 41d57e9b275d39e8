"""simpnet._provenance and simpnet._paths: seeds, digests, commit, CPU; names that become paths."""

from __future__ import annotations

import hashlib
import os
import shutil
import subprocess
from pathlib import Path

import pytest

from simpnet import _paths, _provenance


def test_seed_hash_is_the_documented_function():
    # Collect, eval and the suites derive their seeds from it: changing it changes every result.
    text = "0/paper/simple-seen/3/simpnet"
    assert _provenance.seed_hash(0, "paper", "simple-seen", 3, "simpnet") == int.from_bytes(
        hashlib.sha256(text.encode()).digest()[:4], "little")
    assert _provenance.seed_hash(1, 2) != _provenance.seed_hash(2, 1)
    assert 0 <= _provenance.seed_hash("x") < 2**32


def test_sha256_file_and_machine(tmp_path):
    path = tmp_path / "f.bin"
    data = bytes(range(256)) * 5000  # more than one read block
    path.write_bytes(data)
    assert _provenance.sha256_file(path) == hashlib.sha256(data).hexdigest()
    assert isinstance(_provenance.cpu_name(), str) and _provenance.cpu_name()
    commit = _provenance.git_commit()
    assert commit is None or len(commit.split("+")[0]) == 40
    short = _provenance.git_commit(short=True)
    assert short is None or len(short.split("+")[0]) < 40


def _git(repo, *args):
    return subprocess.run(["git", *args], cwd=repo, check=True, capture_output=True, text=True).stdout.strip()


def _repo_with_results_docs_and_code(repo):
    """A git checkout of three tracked files: a result, a document, code."""
    for rel in ("results/paper/table1.md", "docs/results.md", "python/code.py"):
        (repo / rel).parent.mkdir(parents=True, exist_ok=True)
        (repo / rel).write_text("a\n")
    _git(repo, "init", "-q")
    _git(repo, "add", ".")
    _git(repo, "-c", "user.name=t", "-c", "user.email=t@t", "commit", "-qm", "x")


def test_git_commit_is_dirty_for_inputs_not_for_results_or_docs(tmp_path):
    _repo_with_results_docs_and_code(tmp_path)
    sub = tmp_path / "python"  # asked from below the top, as the package does
    clean = _provenance.git_commit(short=True, where=sub)
    assert clean and "+" not in clean
    (tmp_path / "results/paper/table1.md").write_text("b\n")
    (tmp_path / "docs/results.md").write_text("b\n")
    assert _provenance.git_commit(short=True, where=sub) == clean
    (tmp_path / "python/code.py").write_text("b\n")
    assert _provenance.git_commit(short=True, where=sub) == clean + "+dirty"


def test_benchmarks_name_the_commit_they_are_built_from(tmp_path):
    """cmake/bench_commit.cmake, run at every build of the benchmarks: the header names HEAD,
    dirty by git_commit's rule, "unknown" outside git, and is rewritten only when that changes
    (a configure-time commit named the checkout of the last configure)."""
    script = Path(__file__).resolve().parents[2] / "cmake" / "bench_commit.cmake"
    cmake = shutil.which("cmake")
    assert cmake, "cmake on PATH (the build needs it)"
    repo, header = tmp_path / "repo", tmp_path / "bench_commit.h"
    repo.mkdir()
    _repo_with_results_docs_and_code(repo)

    def built(source=repo):
        subprocess.run([cmake, f"-DSOURCE_DIR={source}", f"-DOUT={header}", "-P", str(script)], check=True,
                       capture_output=True)
        return header.read_text().split("#define SIMPNET_GIT_COMMIT ")[1].strip().strip('"')

    first = _git(repo, "rev-parse", "--short=12", "HEAD")
    assert built() == first
    stamp = header.stat().st_mtime_ns
    (repo / "results/paper/table1.md").write_text("b\n")
    (repo / "docs/results.md").write_text("b\n")
    assert built() == first and header.stat().st_mtime_ns == stamp  # unchanged: not rewritten
    (repo / "python/code.py").write_text("b\n")
    assert built() == first + "+dirty"
    _git(repo, "-c", "user.name=t", "-c", "user.email=t@t", "commit", "-qam", "y")
    second = _git(repo, "rev-parse", "--short=12", "HEAD")
    assert second != first and built() == second
    elsewhere = tmp_path / "not-a-checkout"
    elsewhere.mkdir()
    assert built(elsewhere) == "unknown"


@pytest.mark.parametrize("name", ["ok", "complex-unseen", "a.b", "..x", "x.."])
def test_plain_names_pass(tmp_path, name):
    assert _paths.file_name(name, "field") == name
    assert _paths.inside(tmp_path, name, "field") == tmp_path / name


@pytest.mark.parametrize("name", ["", ".", "..", "/abs", "../up", "a/b", "a\\b", "nul\0", "new\nline", None, 3])
def test_names_that_would_leave_the_folder_are_refused(tmp_path, name):
    with pytest.raises(ValueError, match="^field: "):
        _paths.inside(tmp_path, name, "field")


def test_a_link_out_of_the_folder_is_refused(tmp_path):
    (tmp_path / "root").mkdir()
    (tmp_path / "root" / "link").symlink_to(tmp_path)
    with pytest.raises(ValueError, match="leads outside"):
        _paths.inside(tmp_path / "root", "link", "field")


def test_docs_link_only_files_the_repository_tracks():
    """Every relative link in the tracked Markdown (README, docs/, models/ cards) names a file or
    folder the repository holds: nothing an output folder wrote and .gitignore keeps out."""
    import re
    import subprocess

    root = Path(__file__).resolve().parents[2]
    try:
        listed = subprocess.run(["git", "ls-files"], cwd=root, capture_output=True, text=True,
                                timeout=30, check=True).stdout.split("\n")
    except (OSError, subprocess.SubprocessError):
        pytest.skip("not a git checkout")
    tracked = {p for p in listed if p}
    folders = {str(Path(p).parent) for p in tracked} | {str(q) for p in tracked for q in Path(p).parents}
    broken = []
    for doc in sorted(p for p in tracked if p.endswith(".md")):
        text = (root / doc).read_text(encoding="utf-8")
        for target in re.findall(r"\]\(([^)\s]+)\)", text):
            if re.match(r"^[a-z]+:", target) or target.startswith("#"):
                continue
            rel = os.path.normpath(Path(doc).parent / target.split("#", 1)[0])
            if rel not in tracked and rel not in folders:
                broken.append(f"{doc}: {target}")
    assert not broken, broken
