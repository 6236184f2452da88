"""limbkit.datasets: registry, the resolution rule, verification and download (no network: fake openers)."""

import hashlib
import io
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

from limbkit import datasets
from limbkit.datasets import (
    DATASETS,
    DatasetChecksumError,
    DatasetDownloadError,
    DatasetFile,
    DatasetInfo,
    DatasetNotFound,
    fetch,
    resolution,
    resolve,
    verify,
)

# --- a small dataset of our own, so the rules are tested without depending on the real files ---------------

TOY_CONTENT = {
    "a.txt": b"first file\n",
    "sub/b.bin": bytes(range(256)) * 400,  # 100 kB: arrives in several read() chunks
    "LICENSE": b"toy licence\n",
}


def sha(data):
    return hashlib.sha256(data).hexdigest()


@pytest.fixture
def toy(monkeypatch):
    files = tuple(DatasetFile(path, len(data), sha(data), f"upstream/{path}") for path, data in TOY_CONTENT.items())
    info = DatasetInfo(
        name="toy",
        repository="someone/toy",
        commit="0123456789abcdef0123456789abcdef01234567",
        upstream_folder="upstream",
        licence="MIT",
        citation="Someone, Toy data, 2026",
        description="toy",
        files=files,
    )
    monkeypatch.setitem(DATASETS, "toy", info)
    monkeypatch.delenv(datasets.DATA_ENV_VAR, raising=False)
    return info


def write_copy(folder, content=TOY_CONTENT):
    for path, data in content.items():
        target = folder / path
        target.parent.mkdir(parents=True, exist_ok=True)
        target.write_bytes(data)
    return folder


# --- registry ----------------------------------------------------------------------------------------------


def test_registry_names_and_terms():
    assert set(DATASETS) == {"broad", "imucal", "tyrex", "wise", "xsens-mtmanager", "xsens-xbus"}
    licences = {name: info.licence for name, info in DATASETS.items()}
    assert licences == {
        "broad": "CC-BY-4.0",
        "imucal": "MIT",
        "tyrex": "CeCILL-2.1",
        "wise": "Apache-2.0",
        "xsens-mtmanager": "BSD-3-Clause",
        "xsens-xbus": "MIT",
    }
    for name, info in DATASETS.items():
        assert info.name == name
        assert info.citation and info.description
        assert any(Path(f.path).name in ("LICENSE", "LICENCE") for f in info.files), f"{name}: no licence file"
        assert all(len(f.sha256) == 64 and f.size_bytes > 0 for f in info.files)
        assert len({f.path for f in info.files}) == len(info.files)


def test_upstream_urls_follow_the_raw_pattern():
    broad = DATASETS["broad"]
    assert broad.url(broad.file("01_undisturbed_slow_rotation_A.mat")) == (
        "https://raw.githubusercontent.com/dlaidig/broad/7e2f8189bb4a3ac91eae32c69b6bc87f08a6e2ad/"
        "data_mat/01_undisturbed_slow_rotation_A.mat"
    )
    xbus = DATASETS["xsens-xbus"]
    assert xbus.url(xbus.file("1/output.bin")) == (
        "https://raw.githubusercontent.com/einride/xsens-go/cab43081c6079641d7196dcb298e6c5a9fd09689/"
        "testdata/1/output.bin"
    )
    wise = DATASETS["wise"]
    url = wise.url(wise.file("2064/2064_true.txt"))
    assert url.endswith("/matlab/kinect%2Bimudata/2064/2064_true.txt")
    # Spaces in WISE file names must be escaped in the URL.
    spaced = next(f for f in wise.files if " " in f.path)
    assert " " not in wise.url(spaced) and "%20" in wise.url(spaced)
    assert DATASETS["tyrex"].file("qualisys/Guillaume_Nexus5_NoDist_AR.mat").upstream_path == (
        "datasets/qualisys/Guillaume_Nexus5_NoDist_AR.mat"
    )


# --- resolution ---------------------------------------------------------------------------------------------


def test_resolution_order(toy, tmp_path, monkeypatch):
    repo = tmp_path / "project"
    (repo / "pyproject.toml").parent.mkdir(parents=True)
    (repo / "pyproject.toml").write_text("[project]\nname = 'x'\n")
    explicit = write_copy(tmp_path / "mine")
    env_root = tmp_path / "env"
    env = write_copy(env_root / "toy")
    external = write_copy(repo / "data" / "external" / "toy")
    beside = write_copy(tmp_path / "shared" / "data" / "toy")
    monkeypatch.setenv(datasets.DATA_ENV_VAR, str(env_root))

    assert resolve("toy", explicit, repo=repo) == explicit
    assert resolve("toy", repo=repo) == env
    shutil.rmtree(env)
    # $LIMBKIT_DATA names a folder without the dataset: another copy is used, never silently.
    with pytest.warns(datasets.DatasetFallbackWarning, match="does not exist: toy is taken from"):
        assert resolve("toy", repo=repo) == external
    (external / "a.txt").unlink()  # an incomplete copy does not count
    with pytest.warns(datasets.DatasetFallbackWarning, match="shared data beside the repository"):
        assert resolve("toy", repo=repo) == beside
    shutil.rmtree(beside)
    with pytest.raises(DatasetNotFound):
        resolve("toy", repo=repo)


def test_unusable_explicit_path_is_an_error_even_when_another_copy_exists(toy, tmp_path):
    repo = tmp_path / "project"
    repo.mkdir()
    write_copy(tmp_path / "shared" / "data" / "toy")
    with pytest.raises(DatasetNotFound, match=r"explicit path .*typo does not exist"):
        resolve("toy", tmp_path / "typo", repo=repo)


def test_not_found_message_says_where_it_looked_and_how_to_get_it(toy, tmp_path, monkeypatch):
    repo = tmp_path / "project"
    repo.mkdir()
    partial = tmp_path / "shared" / "data" / "toy"
    write_copy(partial, {"a.txt": TOY_CONTENT["a.txt"]})
    monkeypatch.setenv(datasets.DATA_ENV_VAR, str(tmp_path / "nowhere"))
    with pytest.raises(DatasetNotFound) as info:
        resolve("toy", repo=repo)
    assert isinstance(info.value, FileNotFoundError)
    message = str(info.value)
    for expected in (
        str(tmp_path / "nowhere" / "toy"),
        str(repo / "data" / "external" / "toy"),
        str(partial),
        "2 of 3 files missing",
        "limbkit fetch-data toy",
        "https://github.com/someone/toy/tree/",
        "MIT",
        "Someone, Toy data, 2026",
    ):
        assert expected in message, f"{expected!r} not in the message:\n{message}"


def test_unknown_dataset_name_lists_known_ones():
    with pytest.raises(KeyError, match="broad"):
        resolve("no-such-dataset")


def test_missing_dataset_skips_a_test_with_the_message(toy, tmp_path, monkeypatch):
    monkeypatch.setattr(resolution, "repo_roots", lambda: [tmp_path])
    with pytest.raises(pytest.skip.Exception, match="limbkit fetch-data toy"):
        datasets.pytest_skip_if_missing("toy")
    with pytest.raises(DatasetNotFound):
        datasets.require("toy")


# --- verification -------------------------------------------------------------------------------------------


def test_verify_reports_missing_resized_and_altered_files(toy, tmp_path):
    copy = write_copy(tmp_path / "toy")
    assert verify("toy", copy) == []
    (copy / "a.txt").unlink()
    (copy / "LICENSE").write_bytes(b"toy licence\n\n")  # one byte longer
    altered = bytearray(TOY_CONTENT["sub/b.bin"])
    altered[5] ^= 0xFF
    (copy / "sub" / "b.bin").write_bytes(bytes(altered))
    problems = verify("toy", copy)
    assert len(problems) == 3
    assert any(p.startswith("a.txt") and "missing" in p for p in problems)
    assert any(p.startswith("LICENSE") and "size" in p for p in problems)
    assert any(p.startswith("sub/b.bin") and sha(bytes(altered)) in p for p in problems)


@pytest.mark.parametrize("name", sorted(DATASETS))
def test_the_resolved_copies_match_the_registry(name):
    folder = datasets.pytest_skip_if_missing(name)
    assert verify(name, folder) == []


# --- download -----------------------------------------------------------------------------------------------


class FakeServer:
    """Serves bytes by URL like urlopen does (a context manager with read(n)); counts the requests."""

    def __init__(self, content_by_url):
        self.content_by_url = content_by_url
        self.requests = []

    def __call__(self, url):
        self.requests.append(url)
        if url not in self.content_by_url:
            raise OSError(f"404 for {url}")
        return io.BytesIO(self.content_by_url[url])


def served(info, content=TOY_CONTENT):
    return {info.url(info.file(path)): data for path, data in content.items()}


def no_leftovers(folder):
    return [p.name for p in folder.rglob("*") if p.name.endswith(".part")]


def test_fetch_downloads_verifies_and_skips_what_is_there(toy, tmp_path):
    server = FakeServer(served(toy))
    dest = tmp_path / "data" / "external" / "toy"
    assert fetch("toy", dest, progress=False, opener=server) == dest
    assert verify("toy", dest) == []
    assert len(server.requests) == 3
    assert all(url.startswith("https://raw.githubusercontent.com/someone/toy/") for url in server.requests)

    server.requests.clear()
    fetch("toy", dest, progress=True, opener=server)
    assert server.requests == []  # everything was already present and verified

    (dest / "a.txt").write_bytes(b"edited locally\n")
    fetch("toy", dest, progress=False, opener=server)
    assert len(server.requests) == 1 and server.requests[0].endswith("/upstream/a.txt")
    assert (dest / "a.txt").read_bytes() == TOY_CONTENT["a.txt"]


def test_corrupted_download_is_deleted_and_named_with_both_hashes(toy, tmp_path):
    corrupted = dict(TOY_CONTENT, **{"sub/b.bin": b"\xff" + TOY_CONTENT["sub/b.bin"][1:]})
    dest = tmp_path / "toy"
    with pytest.raises(DatasetChecksumError) as info:
        fetch("toy", dest, progress=False, opener=FakeServer(served(toy, corrupted)))
    message = str(info.value)
    assert "sub/b.bin" in message
    assert sha(corrupted["sub/b.bin"]) in message and sha(TOY_CONTENT["sub/b.bin"]) in message
    assert not (dest / "sub" / "b.bin").exists()
    assert no_leftovers(dest) == []


def test_too_long_download_is_rejected(toy, tmp_path):
    longer = dict(TOY_CONTENT, **{"a.txt": TOY_CONTENT["a.txt"] + b"trailing garbage" * 10000})
    with pytest.raises(DatasetChecksumError, match="a.txt"):
        fetch("toy", tmp_path / "toy", progress=False, opener=FakeServer(served(toy, longer)))
    assert not (tmp_path / "toy" / "a.txt").exists()


def test_failed_request_names_file_and_url(toy, tmp_path):
    partial_server = served(toy)
    del partial_server[toy.url(toy.file("LICENSE"))]
    with pytest.raises(DatasetDownloadError) as info:
        fetch("toy", tmp_path / "toy", progress=False, opener=FakeServer(partial_server))
    assert "LICENSE" in str(info.value) and "upstream/LICENSE" in str(info.value)
    assert no_leftovers(tmp_path / "toy") == []


def test_fetch_from_a_file_url_mirror_with_the_standard_opener(tmp_path):
    source = datasets.pytest_skip_if_missing("xsens-xbus")
    info = DATASETS["xsens-xbus"]
    mirror = tmp_path / "mirror"
    for entry in info.files:  # lay the files out as upstream has them
        target = mirror / entry.upstream_path
        target.parent.mkdir(parents=True, exist_ok=True)
        shutil.copyfile(source / entry.path, target)
    dest = fetch("xsens-xbus", tmp_path / "xbus", progress=False, base_url=mirror.as_uri())
    assert verify("xsens-xbus", dest) == []
    assert (dest / "1" / "output.bin").read_bytes() == (source / "1" / "output.bin").read_bytes()


# --- package weight -----------------------------------------------------------------------------------------


def test_importing_the_registry_modules_stays_light():
    heavy = ("numpy", "pandas", "scipy", "matplotlib", "nbclient", "nbconvert", "tqdm")
    code = (
        "import sys, limbkit, limbkit.datasets, limbkit.paper, limbkit.results; "
        f"print(','.join(m for m in {heavy!r} if m in sys.modules))"
    )
    loaded = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout.strip()
    assert loaded == "", f"importing limbkit's registry modules pulled in {loaded}"
