"""fowt_tune.provenance against git, hashlib-independent tools and fake executables."""

from __future__ import annotations

import shutil
import subprocess

import pytest

from fowt_tune import provenance as pv


def _git(folder, *args):
    return subprocess.run(["git", "-C", str(folder), *args], check=True, capture_output=True,
                          text=True).stdout.strip()


@pytest.mark.skipif(shutil.which("sha256sum") is None, reason="sha256sum not found")
def test_file_sha256_equals_coreutils(tmp_path):
    path = tmp_path / "DISCON.IN"
    path.write_bytes(b"0.25  ! Fl_Kp\n" * 100_000)      # several read blocks
    coreutils = subprocess.run(["sha256sum", str(path)], check=True, capture_output=True,
                               text=True).stdout.split()[0]
    assert pv.file_sha256(path) == coreutils


@pytest.mark.skipif(shutil.which("git") is None, reason="git not found")
def test_git_commit_clean_dirty_and_outside(tmp_path):
    repo = tmp_path / "repo"
    repo.mkdir()
    _git(repo, "init", "-q")
    (repo / "a.txt").write_text("a\n")
    _git(repo, "add", "a.txt")
    _git(repo, "-c", "user.name=t", "-c", "user.email=t@t", "commit", "-q", "-m", "a")
    head = _git(repo, "rev-parse", "HEAD")
    pv.git_commit.cache_clear()
    assert pv.git_commit(repo / "a.txt") == head
    (repo / "a.txt").write_text("b\n")
    pv.git_commit.cache_clear()
    assert pv.git_commit(repo) == head + "+dirty"
    outside = tmp_path / "plain"
    outside.mkdir()
    pv.git_commit.cache_clear()
    assert pv.git_commit(outside) == "unknown"
    pv.git_commit.cache_clear()


@pytest.mark.parametrize("banner, expected", [
    (" OpenFAST\n\n OpenFAST-v5.0.0\n Compile Info:\n  - Compiler: GCC version 12.2.0\n", "v5.0.0"),
    (" OpenFAST-HEAD-HASH-NOTFOUND\n  - Compiler: GCC version 12.2.0\n", "HEAD-HASH-NOTFOUND"),
    (" TurbSim-v2.00.07\n", "v2.00.07"),
    (" Compiler: GCC version 12.2.0\n", ""),
])
def test_openfast_version_reads_the_banner(tmp_path, banner, expected):
    exe = tmp_path / "fake_openfast"
    exe.write_text("#!/bin/sh\ncat <<'END'\n" + banner + "END\n")
    exe.chmod(0o755)
    pv.openfast_version.cache_clear()
    assert pv.openfast_version(str(exe)) == expected
    row = pv.provenance(openfast=exe, discon=exe)
    assert row["openfast_version"] == expected
    assert row["openfast_sha256"] == row["discon_sha256"] == pv.file_sha256(exe)


def test_provenance_without_files_and_package_versions():
    from importlib import metadata

    row = pv.provenance()
    assert row["discon_sha256"] == row["openfast_version"] == row["openfast_sha256"] == ""
    assert row["numpy_version"] == metadata.version("numpy")
    assert pv.package_versions(("no-such-distribution-xyz",)) == {"no-such-distribution-xyz": ""}
    assert pv.openfast_version("/nonexistent/openfast") == ""
