"""The public datasets limbkit is checked against: registry, one resolution rule, verification and download.

None of these recordings was made by the limbkit project. Each :class:`DatasetInfo` names the upstream
repository and commit, the licence, how to cite it, and every file with its size and SHA-256, so that a copy
can be verified byte for byte wherever it comes from.

Where a dataset is looked for (:func:`resolve`, :func:`resolve_copy`), in order:

1. an explicit ``path`` given by the caller (e.g. a notebook's ``parameters`` cell);
2. ``$LIMBKIT_DATA/<name>``;
3. ``<repository>/data/external/<name>`` (where ``limbkit fetch-data NAME`` puts it);
4. ``<repository>/../shared/data/<name>`` (a copy kept beside the repository).

``<repository>`` is the folder holding limbkit's ``pyproject.toml``: the one above the imported package, then
the one above the current working directory.

The two places a user names (1 and 2) are *used* whenever they exist, never passed over for another copy. Such a
folder may be anyone's copy in the registered layout: the whole upstream dataset, other subjects or recordings,
part of the registered files. Every registered file present there is checked against its registered size and
SHA-256 (a mismatch is a :class:`DatasetCopyError` naming the file); every other file is analysed too, and the
copy is reported as *not the registered copy* (a :class:`DatasetCopyWarning`, and the :class:`DatasetCopy` that
:func:`resolve_copy` returns says what was checked, absent and extra). A folder holding nothing of the dataset's
layout is an error naming what was expected. If ``$LIMBKIT_DATA`` is set but has no ``<name>`` folder, limbkit
says so loudly (a :class:`DatasetFallbackWarning` naming both folders) and goes on to the next place: one
``$LIMBKIT_DATA`` serves several datasets, and a user who keeps only some of them there still gets the others,
never silently. The places limbkit manages itself (3 and 4) count only when they hold every registered file.

This module locates and checks files; the one loader here reads the WISE tables (:func:`load_wise_trial`,
:func:`load_wise_peaks`), whose column layout needs explaining; reading other datasets into Recordings belongs
to the loaders.
"""

from __future__ import annotations

import hashlib
import http.client
import logging
import os
import tempfile
import time
import urllib.parse
import urllib.request
import warnings
from dataclasses import dataclass
from pathlib import Path
from typing import Callable, Iterable

from limbkit._io import FolderLock
from limbkit.manifest import sha256_file

DATA_ENV_VAR = "LIMBKIT_DATA"
"""Environment variable naming a folder that holds datasets as sub-folders (``$LIMBKIT_DATA/<name>``)."""

RAW_URL = "https://raw.githubusercontent.com/{repository}/{commit}/{path}"
"""Upstream raw-file URL pattern."""

_CHUNK_BYTES = 1 << 16
_DOWNLOAD_TIMEOUT_S = 60.0
"""Longest wait for one network operation (connect, one read) of the standard opener, s."""
DOWNLOAD_DEADLINE_S = 7200.0
"""Default limit of one whole :func:`fetch`, s: a server trickling bytes just faster than the per-read timeout
still ends (``limbkit fetch-data --deadline``)."""
_PROCESS_START = time.time()
"""Wall-clock time this module was imported: a ``.part`` file older than that is no download of this process."""
_DOWNLOAD_ERRORS = (OSError, http.client.HTTPException, ValueError)
"""What a failed request or a malformed reply raises: socket and SSL errors and timeouts are ``OSError``;
``http.client`` raises ``IncompleteRead``, ``BadStatusLine``, ``InvalidURL`` ... (``HTTPException``); urllib raises
``ValueError`` for a URL it cannot parse."""


class DatasetNotFound(FileNotFoundError):
    """No usable copy of a dataset was found; the message says where limbkit looked and how to get it."""


class DatasetDownloadError(OSError):
    """A dataset file could not be downloaded."""


class DatasetChecksumError(DatasetDownloadError):
    """A downloaded file does not have the registered size or SHA-256 (the file has been deleted)."""


class DatasetCopyError(ValueError):
    """A file of a copy that the registry lists does not have its registered size or SHA-256 (names the file)."""


class DatasetCopyWarning(UserWarning):
    """The copy in use is not the registered copy: registered files are absent or other files are present."""


class DatasetFallbackWarning(UserWarning):
    """``$LIMBKIT_DATA`` is set but does not hold the dataset; another copy is used (both folders named)."""


@dataclass(frozen=True)
class DatasetFile:
    """One file of a dataset.

    Attributes
    ----------
    path : str
        Path inside the dataset folder, forward slashes.
    size_bytes : int
        Exact size.
    sha256 : str
        Hex SHA-256 of the content.
    upstream_path : str
        Path of the same file in the upstream repository at :attr:`DatasetInfo.commit`.
    """

    path: str
    size_bytes: int
    sha256: str
    upstream_path: str


@dataclass(frozen=True)
class DatasetInfo:
    """A public dataset: where it comes from, its terms, and its files.

    Attributes
    ----------
    name : str
        limbkit's name for it, also the folder name (``data/external/<name>``).
    repository : str
        Upstream GitHub repository, ``owner/name``.
    commit : str
        Upstream commit the files were taken from.
    upstream_folder : str
        The upstream folder most files come from (for people browsing the repository).
    licence : str
        Licence of the data (the upstream licence file is one of :attr:`files`).
    citation : str
        How to cite the source.
    description : str
        What it is and what limbkit checks with it.
    files : tuple of DatasetFile
        Every file limbkit expects, licence file included.
    layout : tuple of str
        Glob patterns (relative to the dataset folder) of the data files of the dataset's layout, registered or
        not: a folder holding none of them and none of the registered files is not a copy of the dataset.
    layout_description : str
        The layout in words, for messages.
    """

    name: str
    repository: str
    commit: str
    upstream_folder: str
    licence: str
    citation: str
    description: str
    files: tuple[DatasetFile, ...]
    layout: tuple[str, ...] = ()
    layout_description: str = ""

    @property
    def total_bytes(self) -> int:
        """Sum of the file sizes."""
        return sum(f.size_bytes for f in self.files)

    @property
    def homepage(self) -> str:
        """The upstream folder at the pinned commit, on GitHub."""
        return f"https://github.com/{self.repository}/tree/{self.commit}/{urllib.parse.quote(self.upstream_folder)}"

    def url(self, file: DatasetFile, base_url: str | None = None) -> str:
        """Download URL of ``file``: the raw upstream URL, or ``base_url`` + upstream path for a mirror."""
        quoted = urllib.parse.quote(file.upstream_path)
        if base_url is not None:
            return base_url.rstrip("/") + "/" + quoted
        return RAW_URL.format(repository=self.repository, commit=self.commit, path=quoted)

    def file(self, path: str) -> DatasetFile:
        """The registered file at ``path`` (inside the dataset folder)."""
        for entry in self.files:
            if entry.path == path:
                return entry
        raise KeyError(f"dataset {self.name!r} has no file {path!r}")


def _files(rows: Iterable[tuple[str, int, str]], rules: dict[str, str]) -> tuple[DatasetFile, ...]:
    """Registry rows -> DatasetFiles. ``rules`` maps a local path or folder prefix (ending in ``/``, or ``""``
    for everything else) to its upstream path or prefix; an exact path beats a prefix, the longest prefix wins."""
    files = []
    for path, size_bytes, sha256 in rows:
        if path in rules:
            upstream = rules[path]
        else:
            prefixes = [p for p in rules if p.endswith("/") or p == ""]
            best = max((p for p in prefixes if path.startswith(p)), key=len, default=None)
            if best is None:
                raise ValueError(f"no upstream rule for {path!r}")
            upstream = rules[best] + path[len(best):]
        files.append(DatasetFile(path, size_bytes, sha256, upstream))
    return tuple(files)


# ---------------------------------------------------------------------------------------------------------------
# File tables: sizes and SHA-256 of the copies checked into ../shared/data/ (December 2026).
# ---------------------------------------------------------------------------------------------------------------

_BROAD_FILES = (
    ('01_undisturbed_slow_rotation_A.mat', 3865812, "ad2cec0390a279953084e1de12dfd8d542af55e4ea187e68e8ebb7c316ecb96b"),
    ('02_undisturbed_slow_rotation_B.mat', 3634345, "2ab69f86aab5fcc018399068baaabc725bb4b53862aefbef70eaf0256da1930a"),
    ('04_undisturbed_slow_rotation_with_breaks_A.mat', 4077784, "e414276dc54fd01337a9d26b1c635900e46218f4859f1f011f44dd9994df24e0"),
    ('05_undisturbed_slow_rotation_with_breaks_B.mat', 3892446, "70957bc3e0755c1952115f2b28855b638ff9ee714c75618dd3a89603e4f3a2f2"),
    ('06_undisturbed_fast_rotation_A.mat', 3985202, "61cb32774b40c33d16a172dbe06503b4a3cb0b2d3e9b8eae0df66c313506a8e2"),
    ('07_undisturbed_fast_rotation_B.mat', 3830801, "bc1ed36ec3f8d279a3b81078d229549fd4c55ed8338e42c3bd83ab89146096b5"),
    ('09_undisturbed_fast_rotation_with_breaks_B.mat', 3893155, "355a8bca7c89ba3012a2bad96656bf904d04337dfc2d8e3d50be980eb4e6df28"),
    ('10_undisturbed_slow_translation_A.mat', 3530063, "eee6293f1d0aaf8d0ac025b873667f6f7697acad318057f4fd6a801fb31c93c1"),
    ('12_undisturbed_slow_translation_C.mat', 3428106, "4d17e66737ecbbde3ab753e459d72c8f0a619750802f6fdbbd0e7f0c0e2551e8"),
    ('14_undisturbed_slow_translation_with_breaks_B.mat', 3381452, "3e2e18cc1acbd7f9680d4333660484808bac10382a77c41d9089e66bd8132e13"),
    ('15_undisturbed_fast_translation_A.mat', 3619717, "4290740d09dc3e055dd3cc939d083fa55321a9c90c0cb0aa3a6ffc26c4350951"),
    ('18_undisturbed_fast_translation_with_breaks_B.mat', 3794019, "7ed161c035cbb48fe9431a51cabb5b2dcab84255fd417b7222159ff72cdeb60d"),
    ('24_disturbed_tapping_A.mat', 3831116, "1246fed1680a882a5f4d0dc2ae16e2db9dc90281fbaf1d486c84db1f27db51fa"),
    ('26_disturbed_phone_vibration_A.mat', 3856675, "545dda7c8b00548cfa476d53fa7e520bfae98f40ad2dac1b5686f5fda5117735"),
    ('28_disturbed_stationary_magnet_A.mat', 3927956, "a909fb0b89ff454328cdb1151e6b796082b748a4cb5d6b00986a221649ccff42"),
    ('29_disturbed_stationary_magnet_B.mat', 4007864, "0ce63a5f7255e517de271b9cb4349be84ec2ad3c1151c34b16b29637e3a05762"),
    ('31_disturbed_stationary_magnet_D.mat', 3699928, "8c4bc975757f059728de721468e0d375d124b6b550d0d5a81833d0e68c95c9b2"),
    ('32_disturbed_attached_magnet_1cm.mat', 3064358, "1919d236f89947247ccae26e7ad04a543da47686ea3fab6ad6855b7e0402c4f3"),
    ('33_disturbed_attached_magnet_2cm.mat', 3037631, "23681a20515ca56573e81a56f5d8841cb4f55fafc98cac7624d0cac28b76e441"),
    ('35_disturbed_attached_magnet_4cm.mat', 2962905, "8832fbbd234a63d45cbbbd8fdd897401a0828028655569a50bbfbdad16f48320"),
    ('LICENSE', 18657, "9ba9550ad48438d0836ddab3da480b3b69ffa0aac7b7878b5a0039e7ab429411"),
    ('trials.json', 12177, "9f4a680062fd5b6b500653fe7f8e7dd774dedbf4fe573210328ec8d0d263c2fd"),
)

_IMUCAL_FILES = (
    ('LICENSE', 1073, "ec4e89acd61d1de40f67368ffcf29358a37d88f5357ed88914c354e55a090a0a"),
    ('annotated_session.csv', 409565, "bd4b8f3b4b270d76327523d886d9b056c3b6da405420824b62267fbce30379ff"),
    ('example_ferraris_session.csv', 995473, "18a3b4f83b9526bc9ce9c32461c4e7c787ea239596ad091ce0d293662c0aae3d"),
    ('example_ferraris_session_list.json', 294, "d21e4170b7918ea05d8fa6f247d694250275f42ede28224535c328dad1ca8ace"),
)

_TYREX_FILES = (
    ('LICENCE', 21778, "ea7c5afa28ec9434b90ab8ac9a29af06a3b4c5d80a06407e832348f68a0feaa8"),
    ('UPSTREAM_README.md', 2671, "d1e24f0811bc33a968983506a73fca30a44b90ade5ef004b5fa95280e0ea0157"),
    ('android/Guillaume_Nexus5_Dist_AR/accelerometer.txt', 1096489,
     "3b1e9acb656a3e5e6885132d07c72a8d890a68aedd98e4909076bb3b2e0bf269"),
    ('android/Guillaume_Nexus5_Dist_AR/gyroscope-calibrated.txt', 1182262,
     "417b17a796eba9274a1e1db68bbf37792f7987c1792e19c88cc081cb7134b55c"),
    ('android/Guillaume_Nexus5_Dist_AR/gyroscope.txt', 2066438,
     "ae00fa3ab7f58f3e8ae41286b9548bf0677fbe0075867feeb22093d774f748e1"),
    ('android/Guillaume_Nexus5_Dist_AR/linear-acceleration.txt', 1194497,
     "580b3c4ec1d9f7e5315778cdcdfba203f5281f64fc7b1d702f0488e7ed7d3359"),
    ('android/Guillaume_Nexus5_Dist_AR/magnetometer-calibrated.txt', 268873,
     "c1d63a2e56fe9ad7ce5dfad52913718627487327d0f66f16cb6ca3ad959c21eb"),
    ('android/Guillaume_Nexus5_Dist_AR/magnetometer.txt', 447805,
     "7cc77879cb0074e64d23223d46390197687432aaa2098d07e2baaa7d287e0483"),
    ('android/Guillaume_Nexus5_Dist_AR/record.properties', 111,
     "97e8a8c398c8f55b82557a0bbb5e6b445ceb8f724ddd340242e75b2e4b4e6647"),
    ('android/Guillaume_Nexus5_Dist_AR/rotation-vector.txt', 1700315,
     "6e68b6dcea9b28c08ae2c1298b6cc9e544b41b0c7f9520e88272d544a6b16ac3"),
    ('android/Guillaume_Nexus5_Dist_AR/timeAlignment.txt', 17,
     "d518fff2a71b93aaf3c3cecfeb327daab3aef406f8d6a05f141260317e0cabc7"),
    ('android/Guillaume_Nexus5_Dist_Phoning/accelerometer.txt', 1046313,
     "7629d6fda049360c61879bcd15e292343d4be2588955fa254a046648a3162f51"),
    ('android/Guillaume_Nexus5_Dist_Phoning/gyroscope-calibrated.txt', 1163282,
     "1501a938352a7c2dea9a863eff8f3c1bb3b93f9080b5668dce0092d1fac29b82"),
    ('android/Guillaume_Nexus5_Dist_Phoning/gyroscope.txt', 2048717,
     "306c1d37c18cda3a33965defb397bf215f0a8c59e3579316732195c7deb3c78d"),
    ('android/Guillaume_Nexus5_Dist_Phoning/linear-acceleration.txt', 1173305,
     "54c8dcd1068f65cdea2b866e0028a95c31198c89bfbc4f41b02ed6f148edc872"),
    ('android/Guillaume_Nexus5_Dist_Phoning/magnetometer-calibrated.txt', 272958,
     "57c5d1b1aa309e0acd26181761f446dc1af2b63f3565d7cd60f51e4298149c3f"),
    ('android/Guillaume_Nexus5_Dist_Phoning/magnetometer.txt', 447170,
     "0810256dc33246fcadc90ccab0a058be56d96f1aae2aab9ba88abdb06d4bdba8"),
    ('android/Guillaume_Nexus5_Dist_Phoning/record.properties', 111,
     "760cba042daea2ea348c2afe349fae2af69bd3f3f619eb680d61a3f61336c6a3"),
    ('android/Guillaume_Nexus5_Dist_Phoning/rotation-vector.txt', 1708050,
     "be8697cad9f4c8e2fd24798758fc33f690b975b2e187f4d6c98d0da43730f831"),
    ('android/Guillaume_Nexus5_Dist_Phoning/timeAlignment.txt', 17,
     "14b762d0431b38b6089c53616fe1c2c2a844e77039a805b14c80385c6cdc5ffa"),
    ('android/Guillaume_Nexus5_NoDist_AR/accelerometer.txt', 1100851,
     "0a9fb1da191b7118f59875878f6e7677577eeb12785a571ab3f87abca71ccac5"),
    ('android/Guillaume_Nexus5_NoDist_AR/gyroscope-calibrated.txt', 869688,
     "b05f9079552ba7c2d654e8b9a0681d48052f7e85f1bf5765bf7861a91a0194fd"),
    ('android/Guillaume_Nexus5_NoDist_AR/gyroscope.txt', 1555305,
     "547c802e52592ce21c3a3f2fbe99304ab299e56f5900f5eee895993b575758fc"),
    ('android/Guillaume_Nexus5_NoDist_AR/linear-acceleration.txt', 659782,
     "07cdbf6cc0d44072099b09fd98b43aeb38260f326add418b060c0b569af14e79"),
    ('android/Guillaume_Nexus5_NoDist_AR/magnetometer-calibrated.txt', 277977,
     "e8025bb3118b49b669cf31c601ea585ff1f9ce5d29a6d4924acecf7853e5b909"),
    ('android/Guillaume_Nexus5_NoDist_AR/magnetometer.txt', 452658,
     "e2522125dd66468c10fd6f63b4d655d6dcd6a0628b6fcb6fc9aef033fe90ed80"),
    ('android/Guillaume_Nexus5_NoDist_AR/record.properties', 111,
     "062ff44d8cc8642c09949873fed139105ecca93700dfee7ae23eaaa31eceb671"),
    ('android/Guillaume_Nexus5_NoDist_AR/rotation-vector.txt', 950846,
     "49d735d4c75e8e68515dae4a7ae3e0a7b6b8eb03f8d007866df426c156c2fc1f"),
    ('android/Guillaume_Nexus5_NoDist_AR/timeAlignment.txt', 17,
     "dc6bb39445501f6e4b7e0b9eeabfc0297b94ca75943458284fbd367011ff4cbe"),
    ('android/Guillaume_Nexus5_NoDist_Phoning/accelerometer.txt', 1064091,
     "820cc51c6e8ae763ff5a02b693f48b9af7dc627f0ddcc32f52cc843408deda76"),
    ('android/Guillaume_Nexus5_NoDist_Phoning/gyroscope-calibrated.txt', 1180122,
     "1e046b7f64ded82f6210383a401848d4099b07337350f0e270cb13a00f79f065"),
    ('android/Guillaume_Nexus5_NoDist_Phoning/gyroscope.txt', 2125649,
     "7e6f3e62e44de4233327afb5f6b63a85915905d8688e955777fbaaf37b9e334f"),
    ('android/Guillaume_Nexus5_NoDist_Phoning/linear-acceleration.txt', 1193151,
     "ffb0170896325d618b26c9fbc27f3dabb2d186655fadf8cb4522cb2bf1495660"),
    ('android/Guillaume_Nexus5_NoDist_Phoning/magnetometer-calibrated.txt', 276996,
     "9cc3d6adaf54d945cea2bc25bed679ee19bdf2c09474408d062d929cfddc8004"),
    ('android/Guillaume_Nexus5_NoDist_Phoning/magnetometer.txt', 453022,
     "70795126091b2faee122446e19e5e1f59b1448804ae35abb4e92c83403632abb"),
    ('android/Guillaume_Nexus5_NoDist_Phoning/record.properties', 111,
     "b289b79ec8df4c8b830b9fe26b4beb1092d965e6638232b8c814f9f23a55d4ae"),
    ('android/Guillaume_Nexus5_NoDist_Phoning/rotation-vector.txt', 1733478,
     "b04425943f05af81098217ff9cff97518f084209a2ea18ae3c94a211ad30fa3f"),
    ('android/Guillaume_Nexus5_NoDist_Phoning/timeAlignment.txt', 17,
     "bffafa8e2057658cbff42496fe49a3fb72994aa263a4f273421a18e35dde636b"),
    ('android/Jakob_Nexus5_Dist_BackPocket/accelerometer.txt', 1123679,
     "b64ecfb68ee8536b26de708cbca6399bed424e715c990ff47a2c1a007e2f4569"),
    ('android/Jakob_Nexus5_Dist_BackPocket/gyroscope-calibrated.txt', 1190047,
     "ad8d0b779af12b7b76cf867d23df34d0e047238aa14bd765d046ec9e88839714"),
    ('android/Jakob_Nexus5_Dist_BackPocket/gyroscope.txt', 2165611,
     "24f9e0327f99e459d3b6da49ca4d20730698f0a88715843c1d9547d7739790e5"),
    ('android/Jakob_Nexus5_Dist_BackPocket/linear-acceleration.txt', 1190638,
     "03f6b840d23e6d3de4f022e3b5e4ebe28e2f23a5cc0a492c456d05c288a52c58"),
    ('android/Jakob_Nexus5_Dist_BackPocket/magnetometer-calibrated.txt', 281202,
     "396331b8ba921db8d5851999aa827cbd780a091ab356cef4c6c10e574507ecf4"),
    ('android/Jakob_Nexus5_Dist_BackPocket/magnetometer.txt', 460220,
     "0f778dfe8a88bd52a1ab9875e5ceeed735328f17b7b0aa84c83a5bce934b7c32"),
    ('android/Jakob_Nexus5_Dist_BackPocket/record.properties', 111,
     "3065dd3cd33d2a1f830383241d8b5494c8360f4ac73341ae39e0482e68007950"),
    ('android/Jakob_Nexus5_Dist_BackPocket/rotation-vector.txt', 1773096,
     "4cf152b6531b4682213f46a88efefb87e5a44249555a2ac64d5469a65c64a1cb"),
    ('android/Jakob_Nexus5_Dist_BackPocket/timeAlignment.txt', 17,
     "996893e0c2d59633bc7e6f6bd54c0a3e345510a3339241aca90edde5db91f1df"),
    ('android/Jakob_Nexus5_NoDist_Swinging/accelerometer.txt', 1138755,
     "1175f22cdf7a1a621e780967bd0a75813569373d50317529818f06103f1ffb43"),
    ('android/Jakob_Nexus5_NoDist_Swinging/gyroscope-calibrated.txt', 1210254,
     "dc77b9ca7c6d3d2df5f1fa233f2fb3f6038a52e8082b0436fdb8996cab593619"),
    ('android/Jakob_Nexus5_NoDist_Swinging/gyroscope.txt', 2192983,
     "58c49d8f7a2afcc51f3fa1fc795a4f2983bec89853940cefef164b2e296f2767"),
    ('android/Jakob_Nexus5_NoDist_Swinging/linear-acceleration.txt', 29896,
     "c06495b9651c3190ba4725070aeaeb7aa8f7682b330453ed91ab2d686f6afee0"),
    ('android/Jakob_Nexus5_NoDist_Swinging/magnetometer-calibrated.txt', 293551,
     "28c06aa4a45780f8cc3d7ed1904db2888c1a47739d92efea4997d4d4f4e20a1a"),
    ('android/Jakob_Nexus5_NoDist_Swinging/magnetometer.txt', 489166,
     "ce30819b4f0a55f6dd8627078cc80bfb2a52facfe61ce90a9dc49a77e25c7c68"),
    ('android/Jakob_Nexus5_NoDist_Swinging/record.properties', 111,
     "7032d3dbb1be10189d03b5e6d5ea0f2f747acb1d5cb90878da1d767ddcb11352"),
    ('android/Jakob_Nexus5_NoDist_Swinging/rotation-vector.txt', 1831447,
     "3e2adad8fe31a3de88727b1e008bbe24edf72c89205eaa03c3549ffcef43e1ad"),
    ('android/Jakob_Nexus5_NoDist_Swinging/timeAlignment.txt', 17,
     "54275796349a3787e6d61a49073202d02b2eb530bd31b682124056f03f4520e7"),
    ('android/Thibaud_Nexus5_Dist_FrontPocket/accelerometer.txt', 1044915,
     "2c02fcd501237e583114d700a9f4904e0aa539880e67c885e0e665abc740dd40"),
    ('android/Thibaud_Nexus5_Dist_FrontPocket/gyroscope-calibrated.txt', 1157798,
     "48d4f7db1b8bf518f88a64ecf3b5000d801ea911f7a437b9c33887c25ebeda10"),
    ('android/Thibaud_Nexus5_Dist_FrontPocket/gyroscope.txt', 2094866,
     "f48b68e3bbb142620912fec254a7a4ab47dd3b19e7d721784557d69bedb3cbd8"),
    ('android/Thibaud_Nexus5_Dist_FrontPocket/linear-acceleration.txt', 1159623,
     "7094d4655a187847faf3cd5f232a02a92a0c481a4283e4828c3275d7718119ac"),
    ('android/Thibaud_Nexus5_Dist_FrontPocket/magnetometer-calibrated.txt', 273732,
     "2a83ad86e4cc226014bc40f5faf4755208328d593650b7174cba4c7f4331e112"),
    ('android/Thibaud_Nexus5_Dist_FrontPocket/magnetometer.txt', 444107,
     "30ea478f91f2e5c525dd29af2f30e6b45c9539d429900a51b74feefcd18db9ce"),
    ('android/Thibaud_Nexus5_Dist_FrontPocket/record.properties', 111,
     "7723d905113683d91442074d06ce513038b218fd59046b07e8ff24fb4ac7b31a"),
    ('android/Thibaud_Nexus5_Dist_FrontPocket/rotation-vector.txt', 1702773,
     "14d832bc3c8a16071cd72fac4e8dfa2b1e035e3db7390e55cca127bcab0da9f4"),
    ('android/Thibaud_Nexus5_Dist_FrontPocket/timeAlignment.txt', 17,
     "08840f6470c36c2f75eb660590ecc3697ce39572272e3751d6475cb5bd2a1031"),
    ('android/Thibaud_Nexus5_Dist_Phoning/accelerometer.txt', 1052852,
     "f744143adf054cacb9c8177ecd5c7325961eb14bff71fc7b4ecbaa94e8bfa159"),
    ('android/Thibaud_Nexus5_Dist_Phoning/gyroscope-calibrated.txt', 1160763,
     "c0d769512f7e65f90b0ff5428782450d00a619fce976ab5b4b6857d41327cc0f"),
    ('android/Thibaud_Nexus5_Dist_Phoning/gyroscope.txt', 2093164,
     "f005e6966d83db1f73739e94a8c01cf5e092a07420079f1c9f449fba525368f3"),
    ('android/Thibaud_Nexus5_Dist_Phoning/linear-acceleration.txt', 1158331,
     "4f4777d92429826f41add38dea2db18a2c5f94634633e6563ae74781adf83cec"),
    ('android/Thibaud_Nexus5_Dist_Phoning/magnetometer-calibrated.txt', 268937,
     "6aa8532e767925558f5c91f9e463f92a4035409360d04a6d0ab6dbfe325c281c"),
    ('android/Thibaud_Nexus5_Dist_Phoning/magnetometer.txt', 440321,
     "d1c914543fcffae6d35cf7a4adea4d0e823c81ab74fb30e162f9fe227ee3e201"),
    ('android/Thibaud_Nexus5_Dist_Phoning/record.properties', 111,
     "fd50caa1256ba6a159dd52fe2325f2c147acb758383656f6f8a583e1a2d5daba"),
    ('android/Thibaud_Nexus5_Dist_Phoning/rotation-vector.txt', 1694721,
     "cf0e42e11d2fa8a4413cd91e9e7b8bcefe0807631108cbd8a4daa4e5575358c9"),
    ('android/Thibaud_Nexus5_Dist_Phoning/timeAlignment.txt', 17,
     "bffafa8e2057658cbff42496fe49a3fb72994aa263a4f273421a18e35dde636b"),
    ('android/calib_acc_Nexus5_d1/accelerometer.txt', 459959,
     "ab50fecba9bb60ff5c6319573daa50f500f6901324dd55cab9ba1b547ad2f9ec"),
    ('android/calib_acc_Nexus5_d1/gyroscope-calibrated.txt', 514626,
     "e431495155a4db57069fb54c3dc6d542d05b91f702585c517e102d8ead9e4b07"),
    ('android/calib_acc_Nexus5_d1/gyroscope.txt', 891779,
     "7346f56d2f24bc3557ad05af9c6c517f9c78f08810b964ec62f0a6fdef9cf9d0"),
    ('android/calib_acc_Nexus5_d1/linear-acceleration.txt', 12703,
     "ed31d006fe69210e4ef7b53574218a35c1d0baff2f9e213f1017c55f9b47925c"),
    ('android/calib_acc_Nexus5_d1/magnetometer-calibrated.txt', 114868,
     "5c614ce7dc5c8f2055d5d556b8762a603e1e72479cbbf52307ea3c1832b358a0"),
    ('android/calib_acc_Nexus5_d1/magnetometer.txt', 190847,
     "dc3c29f4548193d56212cc3170327af9c8d80b90567f6bcb7713685949f6d01c"),
    ('android/calib_acc_Nexus5_d1/record.properties', 111,
     "99ba89d86bb9e2b80cdebf790e2271291de50f00d86dea7e709e537c8c294ca3"),
    ('android/calib_acc_Nexus5_d1/rotation-vector.txt', 740810,
     "c21303d73ec602e79615728e2f5d0d9f09382419c7826c72e9cf42d632234de5"),
    ('android/calib_gyr_Nexus5_d1/accelerometer.txt', 199881,
     "f679f3dc74fb51e80a2b59cce3b019cc4ae917418785f447a36c83f082fb57f3"),
    ('android/calib_gyr_Nexus5_d1/gyroscope-calibrated.txt', 218667,
     "7fa4dbc7b8241d46a4678eabc99cfebf95ce7d0ee4535029f5262a759ef7f645"),
    ('android/calib_gyr_Nexus5_d1/gyroscope.txt', 358648,
     "fcd999ecae2646fbee843bbff564ec797714d09409c985ad6baa21f892f59a2d"),
    ('android/calib_gyr_Nexus5_d1/linear-acceleration.txt', 5523,
     "27d38bf584e404ebcdd16d5f674b9925b87b524e6b0bbb12be2dfd3ce06e3afe"),
    ('android/calib_gyr_Nexus5_d1/magnetometer-calibrated.txt', 46026,
     "60f33186054028783cc74c2f15a00a8a2238546570c8007d9eb6685b45d17c4e"),
    ('android/calib_gyr_Nexus5_d1/magnetometer.txt', 78056,
     "009519feb06ccdcdd72789ce99bfbcdf4644bb708c2410aad807e9a27ce3c2b5"),
    ('android/calib_gyr_Nexus5_d1/record.properties', 111,
     "72813037cc545616ceceab85489542826c8cb873b528c5419355e700fb55021c"),
    ('android/calib_gyr_Nexus5_d1/rotation-vector.txt', 306418,
     "c14c8c66faca8fafd2af83237237bec24c8997ddecd24b651920e558e217ffd1"),
    ('android/calib_mag_Nexus5_d1/accelerometer.txt', 241949,
     "346cf067ee5ed641286d1c77131d27e265c335117a1938dd03324e098486b9fc"),
    ('android/calib_mag_Nexus5_d1/gyroscope-calibrated.txt', 249640,
     "5fe3653a7f1aa768afd4808cacef6e608f46a7c43a363823f1b8f0b3d34f671e"),
    ('android/calib_mag_Nexus5_d1/gyroscope.txt', 451008,
     "87c1b6327b3b0673878de3a98bb17e1acda0c1a018a49ce7f0c0203710d0235f"),
    ('android/calib_mag_Nexus5_d1/linear-acceleration.txt', 6243,
     "e424c77fc5443e54b8c2a2b13c94455d32b65312b22e798026c8ce9cb1566995"),
    ('android/calib_mag_Nexus5_d1/magnetometer-calibrated.txt', 60433,
     "347d05060f1809d4f4ea86854298cf723048185ab572623264d096b6da202593"),
    ('android/calib_mag_Nexus5_d1/magnetometer.txt', 99350,
     "f3013173c47765b2ece3370a9a96e0808df1cb7e51c78228952d6db60d82993a"),
    ('android/calib_mag_Nexus5_d1/record.properties', 111,
     "f679778c7045dcc920a1eb7e72cb95e7fd9f6d3591353cd0ab0753fef3257c47"),
    ('android/calib_mag_Nexus5_d1/rotation-vector.txt', 386081,
     "ebeead1356140dfd3f9123a2269061c29d04a1d30d5762fd716040d5195a756e"),
    ('ios/Guillaume_iPhone4S_Dist_AR/accelerometer.txt', 369544,
     "895f3f0dea2a4cfa40685241ad24d42202232184365822e302c8f1926a665ed9"),
    ('ios/Guillaume_iPhone4S_Dist_AR/attitude.txt', 536528,
     "119f8922696f14eb3140059b8fae379b5c54969ebd7861f0de8ab4f847d84fb6"),
    ('ios/Guillaume_iPhone4S_Dist_AR/description.txt', 27,
     "ef5ce3a09d89bad457acd178d39f21d3f65b7fe717edd0d4c550ea6914e8c6c1"),
    ('ios/Guillaume_iPhone4S_Dist_AR/gyroscope.txt', 435859,
     "bb7b3dcfeb6c6aca8baafa1957728f87bf7a78f0c5ec6c111c5c9e208137763b"),
    ('ios/Guillaume_iPhone4S_Dist_AR/magnetometer-calibrated.txt', 473420,
     "c4f179e44247a2f327318b95c5814300c05676f09eca150223d28a493a8c1818"),
    ('ios/Guillaume_iPhone4S_Dist_AR/magnetometer.txt', 182517,
     "0e2478970dc56177f90859e213edc7629dd73751cd0f27a3cf69801379a6fb4d"),
    ('ios/Guillaume_iPhone4S_Dist_AR/timeAlignment.txt', 17,
     "facd6da054cd17b28785fd49aed6c4247592a48bb88abc788eed2ac0feeccd16"),
    ('ios/Guillaume_iPhone4S_NoDist_AR/accelerometer.txt', 423404,
     "a173b3220e4fe50cb0595f8313ceafe5d8ef4e8a755cc17c785f96d5881b1272"),
    ('ios/Guillaume_iPhone4S_NoDist_AR/attitude.txt', 612241,
     "7ce037e0a76e9ed3f4d08324f9dc197cdfb16ab5f6d988513687198791d93538"),
    ('ios/Guillaume_iPhone4S_NoDist_AR/description.txt', 29,
     "40efd5b492655f7e8516649238d098f6ee158e312d723454a281348bcac96c5a"),
    ('ios/Guillaume_iPhone4S_NoDist_AR/gyroscope.txt', 495927,
     "760df389cfd35c2fd32860c5c045fd52ea305113336a496ae145603bb2175c6d"),
    ('ios/Guillaume_iPhone4S_NoDist_AR/magnetometer-calibrated.txt', 542979,
     "4aafbcaaf49cb8b76f73abc1ef3cb19be7741c76fa30c3cd4a65fd16404475b9"),
    ('ios/Guillaume_iPhone4S_NoDist_AR/magnetometer.txt', 204657,
     "fb3f7e6062f5ffcbd2df71dc623037ed948feab3e60ddaa19b8fcaebc1006fac"),
    ('ios/Guillaume_iPhone4S_NoDist_AR/timeAlignment.txt', 17,
     "337777929a3b2c04cf521be8b622bd6b59d109a23f349069c59a6c8175f58a19"),
    ('qualisys/Guillaume_Nexus5_Dist_AR.mat', 2076320,
     "d8b6f9bbea85941228dd3111c90bb53397a83886a96edb4de236fb5b7d6c6f95"),
    ('qualisys/Guillaume_Nexus5_Dist_Phoning.mat', 2076336,
     "28a9bfdd5a6b103882c973f7e8a21b5c4e6bbd09b1f4560b4536bc57c7221b67"),
    ('qualisys/Guillaume_Nexus5_NoDist_AR.mat', 2076336,
     "7735b94c659528bada02f7c6d448b89e6793da0143c9071214cfc95988d3dade"),
    ('qualisys/Guillaume_Nexus5_NoDist_Phoning.mat', 2076352,
     "2b9362d45c46825788b33104254a31b4ebc2c4ce4bc733e81ec771d3a526549e"),
    ('qualisys/Guillaume_iPhone4S_Dist_AR.mat', 2076328,
     "a4b3e199f799038c621a9c46b6c71cb26123173b104f6c2a2cb0b0e11f44a599"),
    ('qualisys/Guillaume_iPhone4S_NoDist_AR.mat', 2076344,
     "a66f9b37bdde7210845a96c0d4fed62408d3c4c97fb440e2271f73af29b47e55"),
    ('qualisys/Jakob_Nexus5_Dist_BackPocket.mat', 2076344,
     "8d6394344eeb694bf15f2e8699eaef02938eb2e77842f635b186d46341ba4ffc"),
    ('qualisys/Jakob_Nexus5_NoDist_Swinging.mat', 2076344,
     "122acea4b1b0df53e4584f588a8fc46545df583bc7a729cd84922f8fa7199d90"),
    ('qualisys/Thibaud_Nexus5_Dist_FrontPocket.mat', 1845856,
     "819a8c2c5aaf29ed4e17a2ae8e647460fb7bb18972290f30485abd350c5dbe9a"),
    ('qualisys/Thibaud_Nexus5_Dist_Phoning.mat', 2076344,
     "ba0b61062131172391d4c07ee6ece8d674e41046927b0c6bde9ff59aa16d90da"),
)

_WISE_FILES = (
    ('1111/1111_WISE+KINECT_testing_08-31-2019 18-13_lef.txt', 25290, "4cbf290b3aeab4c4d0c28a7842ba7cd0593989c5a72656b0f7a741001cd38e4b"),
    ('1111/1111_WISE+KINECT_testing_08-31-2019 18-14_lbd.txt', 25209, "8b29a1bad8e1a2ed491d86eac592c79a47d5da6b68603715f059d040a9c17017"),
    ('1111/1111_WISE+KINECT_testing_08-31-2019 18-15_lelb.txt', 24841, "6972995789d95a289a5d2b7ccc2204163e917f580fc271806166372e8c96736d"),
    ('1111/1111_WISE+KINECT_testing_08-31-2019 18-16_lelb1.txt', 25431, "ff23518408634b467847c514fb96fc18560bf75c334f565452c397e8dad6d077"),
    ('1111/1111_WISE+KINECT_testing_08-31-2019 18-17_lie.txt', 24842, "6fe443456eba6a3d810da38cd578b7412ea7cf7ae4d9577b65be8e49f0ac8dbd"),
    ('1111/1111_WISE+KINECT_testing_08-31-2019 18-18_ref.txt', 25218, "8e5723c6c0f40c9ee5d9b12a06088b44b560b415d31ee1a331be34e1259872f7"),
    ('1111/1111_WISE+KINECT_testing_08-31-2019 18-19_rbd.txt', 25228, "31efa30b22bb3b5b07ceb61cfdf67f50892f9d3fbcb6c084faddad863ed5b3f2"),
    ('1111/1111_WISE+KINECT_testing_08-31-2019 18-20_relb.txt', 24637, "8e7841bf5ac97a27ac30ed29d3938e4190541d1ede510a210cf96a56b9e6cc5c"),
    ('1111/1111_WISE+KINECT_testing_08-31-2019 18-22_relb1.txt', 25406, "3c516d3c3b46e9977e2e90569d3f0d55b32ab046ce0fda45615f44c30b92a1ce"),
    ('1111/1111_WISE+KINECT_testing_08-31-2019 18-23_rie.txt', 24475, "d636b00baf222fa4a50049e706d7f2e3d6dbaab90ef58b1cbc6a9a96fe5d7691"),
    ('1111/1111_true.txt', 3900, "50e8b85af1530e7d6806029af79edeb0fc84563a235cce59003cb2d0231b2008"),
    ('1546/1546_WISE+KINECT_testing_09-02-2019 12-58_lef.txt', 24383, "61936f569eec2b4c5bf067ef41427bd322412cd52fe91acd05c49cc04e2ad14c"),
    ('1546/1546_WISE+KINECT_testing_09-02-2019 12-59_lbd.txt', 24137, "efc8d5eb635303a3aa92549fe17880c0f2a66291859d8163c1e9397622d0b18e"),
    ('1546/1546_WISE+KINECT_testing_09-02-2019 13-00_lelb.txt', 17667, "879c964f20cb788f3408c77724fe0e45036dc7ab5049fbb9353c94317fd46c24"),
    ('1546/1546_WISE+KINECT_testing_09-02-2019 13-01_lelb1.txt', 24633, "2431afe6a5cd1655e3cbc75090861496644a618600468c9e604001f697d578dd"),
    ('1546/1546_WISE+KINECT_testing_09-02-2019 13-02_lie.txt', 24232, "1ec1940a1f927a87c50ebe835a494db44857a6dcca5b0972370e55dc9e2a7270"),
    ('1546/1546_WISE+KINECT_testing_09-02-2019 13-03_ref.txt', 4441, "81f0b8d59d63be5b406e83474e615f3b7591740d4bec58ea9ff559693243807e"),
    ('2064/2064.txt', 966, "e9c846f477462862ea592170a688d59f83321f8c18832e4a629fc462d605c3d7"),
    ('2064/2064_Mean_2SD.txt', 4296, "119310b5ee7873dcf8d6ce8cdbcf66a8815c6ca89fb1433f8b2da77107b7b1f9"),
    ('2064/2064_Mean_3SD.txt', 4303, "cc894b73ebd80a14e88c47c4eccb58a57cac5a23df37c319a84bd3f88e3e6954"),
    ('2064/2064_WISE+KINECT_testing_08-01-2019 16-45_lef.txt', 24489, "7f952b2ab7b1a53ba38b7b171485db283b038ed9d008c8713f2dc830eea32402"),
    ('2064/2064_WISE+KINECT_testing_08-01-2019 16-46_lbd.txt', 24201, "2a7367ad4cd8bab1bff2a111352673b012d3897903a03f88a9d19a7e42f57934"),
    ('2064/2064_WISE+KINECT_testing_08-01-2019 16-47_lelb.txt', 23720, "bfd393f19e1ec653147d4a6db7dde63caef2b999674ff04b68e7d87923efca30"),
    ('2064/2064_WISE+KINECT_testing_08-01-2019 16-48_lelb1.txt', 24273, "7f3a89cd9412ab33e5a9bce315b06a68b963a0ac22cd73087ad5aea8a3ef3bfd"),
    ('2064/2064_WISE+KINECT_testing_08-01-2019 16-49_lie.txt', 24122, "1269d5483f7efc9d638cf22ad314dea26c02c28cf83645eeed1fc5571781c909"),
    ('2064/2064_WISE+KINECT_testing_08-01-2019 16-50_ref.txt', 24638, "202fa072820112f626926fd23361e859d9d02f481f2acce56814fc954351a90a"),
    ('2064/2064_WISE+KINECT_testing_08-01-2019 16-51_rbd.txt', 24687, "45fc246af16e46d1dbf89db384c973a10d07e9af78a5f1be769fd1e322a2ff60"),
    ('2064/2064_WISE+KINECT_testing_08-01-2019 16-52_relb.txt', 23463, "58b99437f8d81b47bcc96929016b4172448c655566bafe6db82218956f10bad0"),
    ('2064/2064_WISE+KINECT_testing_08-01-2019 16-54_relb1.txt', 24019, "e1fe5e8f531cbef26d0e637b7e83c4ec983cfd9c19bc4fce25d9a5ae0bd54bb6"),
    ('2064/2064_WISE+KINECT_testing_08-01-2019 16-55_rie.txt', 23014, "3691878dc598c16598f7037a7020cf7ef653307866589fc3f961804a6fccb24f"),
    ('2064/2064_dtw.txt', 3937, "14fc8c86cddf38be1cb8ae1f5671a732548cc2a2262afc93d825f40dbab13eff"),
    ('2064/2064_dtw_normalized.txt', 3964, "b712d160c5721fe7103a26ec75033cac3a8b4b7ca4775b71ccf86bc922ca70ea"),
    ('2064/2064_true.txt', 3976, "ab81c5eedf648797f256f05dad3b45e081fc57cc8654090b857cd10d16cd5103"),
    ('2463/2463.txt', 987, "c4b9108bcf5c81a8e9144bf4d90b5c248d6200b5aef88a1c6dc54a78439bc9c1"),
    ('2463/2463_Mean_2SD.txt', 4292, "044a6fee2f31b344188187f0b97efac37b40ef94b5376e42bfe52a1532e78fa7"),
    ('2463/2463_Mean_3SD.txt', 4308, "4cdd4e1b16f6a363d8ed4c48d5a529b9c6beef834828b81f0c1bc665c2d23d40"),
    ('2463/2463_WISE+KINECT_testing_08-01-2019 17-43_lef.txt', 24611, "f2e4247a04032b612e4f266d37b1fe56aa985e0f0db36bb84ebdfc7f856658ae"),
    ('2463/2463_WISE+KINECT_testing_08-01-2019 17-44_lbd.txt', 23859, "4c4e687c759d489adc0675d4a66a03a94184b06451f35009420a335f3367991b"),
    ('2463/2463_WISE+KINECT_testing_08-01-2019 17-45_lelb.txt', 23591, "a32a303973bbb5a98a3960edc4b1f1432c0542fa95e074a7be69e165709e07b9"),
    ('2463/2463_WISE+KINECT_testing_08-01-2019 17-46_lelb1.txt', 24630, "8a053f0bbe386124ddaff21201e83d5e9f35ad1a4094d0db29a0f467cf1ed8ad"),
    ('2463/2463_WISE+KINECT_testing_08-01-2019 17-47_lie.txt', 23970, "920815ecf2541848bc0752c2803526f1c0de2b7eb9d4b31d0ca94a56a3f1257e"),
    ('2463/2463_WISE+KINECT_testing_08-01-2019 17-48_ref.txt', 24247, "7151084e8ea03d7c8113ee80b1cac6e6b2563723474dcebd103d4e57d25bf532"),
    ('2463/2463_WISE+KINECT_testing_08-01-2019 17-49_rbd.txt', 23916, "f96322fda03af83418c3653779ab535156f04d2eae625cb07cc35bc0005f1f0d"),
    ('2463/2463_WISE+KINECT_testing_08-01-2019 17-50_relb.txt', 23903, "e6ba7b53f7415163352a9b16bf3f2b3639513c1822ad37d001f277fd5f5afd67"),
    ('2463/2463_WISE+KINECT_testing_08-01-2019 17-51_relb1.txt', 24742, "a889259b5011c3cbf5b6265d4f83b1971bf7e1e683908d38d3148872711b79a4"),
    ('2463/2463_WISE+KINECT_testing_08-01-2019 17-52_rie.txt', 24371, "f94e2c503c8c5af88b6e43d686d7bbbfea5d3c01ad4fc3edda9b4d9c393704f1"),
    ('2463/2463_dtw.txt', 3869, "c0b3718af15fdb0ac6963eb8c30b6aa91a7ef171886f4a6837bb62d2f2a3ed39"),
    ('2463/2463_dtw_normalized.txt', 3878, "5993b5fa8328e4127b75c59fbb65df086fa0c41322a7857a155ea3e817b0eacb"),
    ('2463/2463_true.txt', 3962, "70c8ce392abe4aea5e2d9b06a84c32c908794cee1cfcf9c56495d7a6e4802f23"),
    ('2990/2990.txt', 3964, "f26cad9138d84a32872ecc284e48aac1f1a46195f9766db49862f29ac8949eb2"),
    ('2990/2990_Mean_2SD.txt', 4346, "8d98691158c4b6b4a9de4e1a79a01e46d63558cf5aa2bf4a1efb0610d1e6e786"),
    ('2990/2990_Mean_3SD.txt', 4353, "aebb51d5f58ae1578b90a1732a8a63b55c9085eb9acd3307167b8babc92600d9"),
    ('2990/2990_WISE+KINECT_testing_07-22-2019 17-20_lef.txt', 24836, "23e153bd34b5d2d8f3ae26794202cb27b65fb7991bfc4d691b9bcd56c1a36b40"),
    ('2990/2990_WISE+KINECT_testing_07-22-2019 17-21_lbd.txt', 24533, "90abbb07a7b7d77b29f15d8a72ae94d07cd8e97c5d45474d6e25d85bf7472e21"),
    ('2990/2990_WISE+KINECT_testing_07-22-2019 17-22_lelb.txt', 24249, "0a15ef1d5834190f2153a8bc6d5d05e6c6faa12763e6b6d84bbf5f884a4340ee"),
    ('2990/2990_WISE+KINECT_testing_07-22-2019 17-23_lelb1.txt', 25423, "ddbcdd72bbc5cca0529545d8b78444bf16dddaf3bd6f492f63dc0f6a4d078dbf"),
    ('2990/2990_WISE+KINECT_testing_07-22-2019 17-24_lie.txt', 24156, "baa9c72bd643d8231b382325cc9a1077382fcf4dc1cd865f289af517bc0bed95"),
    ('2990/2990_WISE+KINECT_testing_07-22-2019 17-25_ref.txt', 24608, "7c83e9b011923037794224fbe08d7e5145c6ec2fc7885c199fbb358823f8e36c"),
    ('2990/2990_WISE+KINECT_testing_07-22-2019 17-26_rbd.txt', 24462, "2e61d2742e1fbfb381005d39d09f1561d605f6a1cb0b5e609f9f691fbbf48250"),
    ('2990/2990_WISE+KINECT_testing_07-22-2019 17-27_relb.txt', 24257, "f65cd35375cceb4912bb2f9eddbad1ea57789d17d0e9b6b7fbc6eff62d61df57"),
    ('2990/2990_WISE+KINECT_testing_07-22-2019 17-28_relb1.txt', 24901, "8da5362c267a16f4419327135785acfe6e604ebda96ec7269777a758ea4f74e7"),
    ('2990/2990_WISE+KINECT_testing_07-22-2019 17-30_rie.txt', 24313, "036f2f277044ae269c3b80582a443ffba11a01ed153be5e1d31876c6f91a607f"),
    ('2990/2990_dtw.txt', 3970, "77c959e6c87360f6e1b54bee66e04af432ba2430c45616039ce243ef954f9566"),
    ('2990/2990_dtw_normalized.txt', 3966, "742946587b5c338fd24e0740848bf85124cffc4b5e52a6841bb49a25f5ca4587"),
    ('2990/2990_true.txt', 4008, "312bc9ee204f15ff0e63d3f4ab1e603d9356f1762d689c2da9c7baa4d1f2c1d2"),
    ('312/312.txt', 1142, "6d5f5ad663702ceea5c808f739a1e062ca8ef356d3e87b835df1447e7ba146d1"),
    ('312/312_Mean_2SD.txt', 4333, "0c02ea94363e459c928486847a646fb4f7b3c40ac042505d94c6ca9bf9cdfb4d"),
    ('312/312_Mean_3SD.txt', 4352, "fee24a3be120da33d2cf5ca8e6b001eeb3b751130476ec3be6418f909e78d28e"),
    ('312/312_WISE+KINECT_testing_07-21-2019 19-33_lef.txt', 25277, "562fda9067ac7d3028e8d65fdab1cb3361bc487796b5edd8707797797d73737c"),
    ('312/312_WISE+KINECT_testing_07-21-2019 19-35_lbd.txt', 25047, "22dde137d79fbbb86381c978baa05982ac0f1a1efc06e215e9211056a62d7219"),
    ('312/312_WISE+KINECT_testing_07-21-2019 19-36_lelb.txt', 24204, "9fc782d49ca46dd4506b637359a7416569a34855e34f3d3372c9b791dec49130"),
    ('312/312_WISE+KINECT_testing_07-21-2019 19-37_lelb1.txt', 25317, "db7a7c4d43859207e7932c36ba942df93b13296695eec6c0a23398ec3c1878ec"),
    ('312/312_WISE+KINECT_testing_07-21-2019 19-38_lie.txt', 24591, "dd324ea8bc1b10633e7dabea4b43c71c3a530f8891c4033655fa59d57e044c39"),
    ('312/312_WISE+KINECT_testing_07-21-2019 19-39_ref.txt', 25069, "ac178bd964632102942311e28593810d3ec1dbb326b406b4259200f7c2dde268"),
    ('312/312_WISE+KINECT_testing_07-21-2019 19-40_rbd.txt', 25040, "30d959c642e1dc6ceb73d111762b796fd0606edd5b478d50bc357c23c1b546d6"),
    ('312/312_WISE+KINECT_testing_07-21-2019 19-41_relb.txt', 24715, "208cf1917e9f0565d91f0e807741d50d49e157569f07203a0be1af9b1db73b8d"),
    ('312/312_WISE+KINECT_testing_07-21-2019 19-42_relb1.txt', 25383, "2f857eb7f8e7a16fcd87bb9958ad2d26d44ef9005fe7946c008219d072c8850f"),
    ('312/312_WISE+KINECT_testing_07-21-2019 19-43_rie.txt', 24601, "08c74b46df2455abf1bd14403a63e6a1a6d420f0dd54769b9ae1152aaa7098fd"),
    ('312/312_dtw.txt', 3960, "8e3ee27efd525bc85d52c9095034f32812ea9decb950a7b516e37db4029ee541"),
    ('312/312_dtw_normalized.txt', 3970, "f74761b91b81aa8925831331594a8b12577e4e16f41764da16bdcc9184aa88f3"),
    ('312/312_true.txt', 4005, "a6160bf0a86acda8beefbb7d0b3f49acddc4acf498f12b5e4c8edc4ef9b1d25b"),
    ('3154/3154.txt', 3971, "c9692894b7ea54538462e5422bb1f9f2138db3cfef18d67a3066233e6ca59670"),
    ('3154/3154_Mean_2SD.txt', 4320, "293e43b5394e7c00c7f9193fbfeafa7bcc8e3511bbd0d75b27885c675b9faaa0"),
    ('3154/3154_Mean_3SD.txt', 4327, "236944841169831f97fc0d8e250a3a1502f516f9514c22553eb7aa51b2d78388"),
    ('3154/3154_WISE+KINECT_testing_07-23-2019 11-27_lef.txt', 24312, "b1e9dd6c1fe4ece00c83be2578953d96542725e6760ff82f3c7942d480583409"),
    ('3154/3154_WISE+KINECT_testing_07-23-2019 11-29_lbd.txt', 24127, "b70e42d8e0e3f412c53980124e6989ea67225bc73e185db5833e3d5737f7187e"),
    ('3154/3154_WISE+KINECT_testing_07-23-2019 11-30_lelb.txt', 23515, "d1751d9ac4c36145ad7b2c0a1cd7b433ad68c4c543c51987afa58e7c4b39b9ed"),
    ('3154/3154_WISE+KINECT_testing_07-23-2019 11-31_lelb1.txt', 23901, "51da7180191a13bfdbe1564e366a3dd654f5e0cc8129b44f03986f05d5e3957a"),
    ('3154/3154_WISE+KINECT_testing_07-23-2019 11-32_lie.txt', 23527, "9d1453ff6027fdf0fdb81d2b0730f134737abb742b3931959bfd82aa74a34f0f"),
    ('3154/3154_WISE+KINECT_testing_07-23-2019 11-33_ref.txt', 24473, "523273d3d8f03cff5db67a55bbf2286afb14468cc872fff1d95161a5b78dbfbf"),
    ('3154/3154_WISE+KINECT_testing_07-23-2019 11-34_rbd.txt', 24663, "916e815c8defb05a308cedcec6284f2c15d41368db544c29c4f3da3e2dc291f0"),
    ('3154/3154_WISE+KINECT_testing_07-23-2019 11-35_relb.txt', 23410, "0da4436b8a167e09ec1c7034127fc09154da390aabf9c3bae0f9a2c110e693d3"),
    ('3154/3154_WISE+KINECT_testing_07-23-2019 11-36_relb1.txt', 24304, "858808a7503fdc7fd6ff28ba20e69b3b7be2309f277fefbffa8a15a7e54e586f"),
    ('3154/3154_WISE+KINECT_testing_07-23-2019 11-37_rie.txt', 23335, "9c9a932c79925dceef3cd74be6b4ee58411799569dde14e7af0841841c8e09d9"),
    ('3154/3154_dtw.txt', 3933, "c72fd919ef742ce114adfff20eeb36b2751f6508e4596a523e3e255642ca5141"),
    ('3154/3154_dtw_normalized.txt', 3950, "523d3086bc08a641c8996835fe93a32133d8c297037b097a7de9202674e7f8e9"),
    ('3154/3154_true.txt', 3975, "d7874e38f93059c9895af5ea3132a081ac8816531c579518c640ff0b81b5a672"),
    ('3162/3162.txt', 3723, "0928cbb6808152d8af34454678667d9ae615e03c0fd8d8c56481e389e1d1d23a"),
    ('3162/3162_Mean_2SD.txt', 4332, "c89ae45dcfac686ff0d126067158aa1c9f8831509e47c7210cb3d1608284538f"),
    ('3162/3162_Mean_3SD.txt', 4335, "3a77056324713f6d0f7a1f58c1a9325f637e28114035a75290ccef1dae107855"),
    ('3162/3162_WISE+KINECT_testing_08-01-2019 17-12_lef.txt', 24825, "6840ea777225e7f9483456324bad97da20575502bbcab4e44ef5c899180bbd93"),
    ('3162/3162_WISE+KINECT_testing_08-01-2019 17-13_lbd.txt', 24350, "0818d8a5fde96b119b581e5ea55d5b505309b67e3be370f1f28bb9b7f5de3cbe"),
    ('3162/3162_WISE+KINECT_testing_08-01-2019 17-14_lelb.txt', 24049, "301ef15f1409ec8425a902516f661c69b05d8bceb10c0fffdb63501ff7693c54"),
    ('3162/3162_WISE+KINECT_testing_08-01-2019 17-15_lelb1.txt', 24944, "3a849eadc4d566a4ac3a3c18070294d905cb59cf532a43a91a402455c4eb9506"),
    ('3162/3162_WISE+KINECT_testing_08-01-2019 17-16_lie.txt', 24707, "623db89e5cae5afd9f869d0fb1828dd35f2bd2c37746451b068ba70c65a07875"),
    ('3162/3162_WISE+KINECT_testing_08-01-2019 17-17_ref.txt', 24380, "70d0ad3284e8518022a58892ffdd63c04319fec1e472fa26fa23fb1a2c63df8d"),
    ('3162/3162_WISE+KINECT_testing_08-01-2019 17-18_rbd.txt', 24204, "4725ec8741383f12c80e0deb23a8ee2b5687eab02ff99d5cdbfcac314d48a349"),
    ('3162/3162_WISE+KINECT_testing_08-01-2019 17-20_relb.txt', 23688, "4e89de41de95e04c4a3514493e43c7b82eb77466a2811e9f1812eda12b8a07ad"),
    ('3162/3162_WISE+KINECT_testing_08-01-2019 17-21_relb1.txt', 23231, "f326ab6b1210951838a3e35f431d61adb687cfdb49f8659eed95c2a42b47f502"),
    ('3162/3162_WISE+KINECT_testing_08-01-2019 17-22_rie.txt', 23852, "d508dedff33d0e10a8952c1cfbfd39b59338d45bb4abf29b29d4b471f6d99742"),
    ('3162/3162_dtw.txt', 3905, "d81f706c22fdedebc0ddde393c183e0e64cdb9ccf928a0a5fd42ac964ff9b4c1"),
    ('3162/3162_dtw_normalized.txt', 3923, "e28fb3570155f79c7ad7df768e6669a7b8e459acc730a90f72619b3f8e911c9a"),
    ('3162/3162_true.txt', 3975, "4398398e78a88a1ca819ba55a4c8b7021639f2acf802c6f715e3d14e5e644e8d"),
    ('3380/3380.txt', 3964, "05b860ccdcf42b556fa5273dfce91fb3faf480a693e6d74b8b5fd34c9f291612"),
    ('3380/3380_Mean_2SD.txt', 4334, "a75dbd0800432303d98892dc2e7825597cda2488dcda559f00563a2472583cc4"),
    ('3380/3380_Mean_3SD.txt', 4346, "0de7a401f2205409ea0752e8e0445b6d88989bbba67ab65ed8675d7e0f4fbabd"),
    ('3380/3380_WISE+KINECT_testing_07-22-2019 11-34_lef.txt', 25380, "5e4882d0fd37128048949bd1164b0f296a99e6224ac9738d4592aa9669915c5a"),
    ('3380/3380_WISE+KINECT_testing_07-22-2019 11-35_lbd.txt', 24987, "dac573d96247f29d05abb5c672ed44bd49b0f7ec2a0df07da448d845cb3eb6f2"),
    ('3380/3380_WISE+KINECT_testing_07-22-2019 11-36_lelb.txt', 24506, "e77da4c69e02905d1139044278f8c9d29135984074ad59979cf4dd558426575f"),
    ('3380/3380_WISE+KINECT_testing_07-22-2019 11-37_lelb1.txt', 24931, "fd7ff54c48a84c842e47be37c829018889e10ec95b22cb9fa58526a2c9c0005f"),
    ('3380/3380_WISE+KINECT_testing_07-22-2019 11-38_lie.txt', 24657, "7b50a568bfaa6fc7ba3645e4923c7b35dfb44950357d081d304faba3f975f234"),
    ('3380/3380_WISE+KINECT_testing_07-22-2019 11-39_ref.txt', 24679, "a0a85c7d0bc1e05524a1abcea1e31d48b5db363ee3f709595970d4a14d36e992"),
    ('3380/3380_WISE+KINECT_testing_07-22-2019 11-40_rbd.txt', 24682, "b6a667b80b4d2fd6ec9ddd08e5223c35542cc1f25045ccb9faf6f63c0eeb7085"),
    ('3380/3380_WISE+KINECT_testing_07-22-2019 11-41_relb.txt', 24311, "782e60a47fa0692ee17041674c4e62ffcc42318c73903969ddf474b1d6e6b8f1"),
    ('3380/3380_WISE+KINECT_testing_07-22-2019 11-43_relb1.txt', 24701, "d5690e40d04eaa3ca3997d8c9a3c0ec9ef25daa29254e473d2ccd885d9ea1fd6"),
    ('3380/3380_WISE+KINECT_testing_07-22-2019 11-44_rie.txt', 24331, "c3589f618ee4954b48d9db78b7e015419c8acce361c1ad5f48f6b8631c62e6c0"),
    ('3380/3380_dtw.txt', 3942, "013dda07c30768ec4e0585a73b2df8782a345e425f0deb3ba3d16468170f6250"),
    ('3380/3380_dtw_normalized.txt', 3970, "eca688d7bd2c10aab3438b2bc48b4b467be7f1fdf8984c7a41d279c0e429c4a2"),
    ('3380/3380_true.txt', 3990, "8413d6e087f60585e707219451710ce629fa62a38773b0b7fe32ff562972ce67"),
    ('3409/3409.txt', 3891, "3bb1c615960e3d2148278bd4b1e4f8232d6e498031344cc3843962e3487ac2e4"),
    ('3409/3409_Mean_2SD.txt', 4296, "c4dc26439d0ea4a80179f4039e5823a10ad373f7a71c27eee3d162b5bf7e884d"),
    ('3409/3409_Mean_3SD.txt', 4308, "6806612cfa79a8c6ba1ff6b7ae8b440fe928721d4eafa7f3ea75a8ae971c2026"),
    ('3409/3409_WISE+KINECT_testing_07-22-2019 12-30_lef.txt', 24706, "c20138628a41b0c42460aed5a2470cb57fcb836286c9325a81b3905ec635a1ee"),
    ('3409/3409_WISE+KINECT_testing_07-22-2019 12-31_lbd.txt', 24262, "3934980b0eee8fbc550213707a6ce56f80e009357f26f81a8c6fa6dac984ea70"),
    ('3409/3409_WISE+KINECT_testing_07-22-2019 12-32_lelb.txt', 23654, "110de38ca7bb6e657223234aa248fd2c5d441498da8bb6f77ba2871d7195757b"),
    ('3409/3409_WISE+KINECT_testing_07-22-2019 12-33_lelb1.txt', 24724, "4a7b0f1e1f5985c088107774f39fea1572f91cffeae26ae9dfe1e37aa7101983"),
    ('3409/3409_WISE+KINECT_testing_07-22-2019 12-34_lie.txt', 24136, "a50a96c61442c89fe6d2a80c60626de8a7dd0df200a4fef1f947cf9d9decc88d"),
    ('3409/3409_WISE+KINECT_testing_07-22-2019 12-35_ref.txt', 24388, "a7dc5118f4203db97e05addb522b03d20ed93e32728bcfbb5190faf9e8937d7e"),
    ('3409/3409_WISE+KINECT_testing_07-22-2019 12-36_rbd.txt', 24347, "5c15578b4990183d1a0281802edbe48caf59236f2637479bb7e25178e1095732"),
    ('3409/3409_WISE+KINECT_testing_07-22-2019 12-37_relb.txt', 23856, "4bf438971959f20eb840a251b031a7e0b95744deea74e06520d7e4e74674a336"),
    ('3409/3409_WISE+KINECT_testing_07-22-2019 12-38_relb1.txt', 24671, "1d9f2ddd951c549ddbd4d1c1ba51baabb027fed21f257d62beeab52dcb694435"),
    ('3409/3409_WISE+KINECT_testing_07-22-2019 12-40_rie.txt', 24031, "e5d54d4e43c6928bdfc28cb841db2c4ab76a9089b3d0147bf76e8e738f58605f"),
    ('3409/3409_dtw.txt', 3905, "07d1064a5d37623b1f0bb0d3429faf1754c98b95c1f2ec875403edd4566951d3"),
    ('3409/3409_dtw_normalized.txt', 3922, "4fdabd3ec148ba50a06d46b585bcac560408e6b47ae2a95066a5cb1c099634a6"),
    ('3409/3409_true.txt', 3955, "e3cf90c88b5a5fcd396422f246ef992120369cdf28b6f9c40fb0dfd3c28c8d5b"),
    ('LICENSE', 11357, "c71d239df91726fc519c6eb72d318ec65820627232b2f796219e87dcf35d0ab4"),
)

_XSENS_MTMANAGER_FILES = (
    ('LICENSE', 1457, "c0e3883983b56ac6dc57eb63633aee2642a97b179c4ed7d7cea759a545fa932a"),
    ('data_xsens.txt', 124662, "4596ba0bf95d55157746d99de74e237672031e396152e21625be46bf5265a8b6"),
    ('walking_xsens_lowerLeg.txt', 448793, "2241e833e5f510cb4864d91cfcefe87413641c4d0f7ad970f11d13a341574081"),
    ('walking_xsens_upperLeg.txt', 446776, "eea52197f69cfcc94fcd643aca69ec74a6f99acd688ae3a629c012764af6dadf"),
)

_XSENS_XBUS_FILES = (
    ('1/messages.golden', 28774, "5de3723feb7b7707ab1349d6d28180e119541d19a00567d10cf987eaa97811ea"),
    ('1/output.bin', 14337, "a52fb0ce89000b9f0fc3f2bbf876ff392d37e751cd21a09cb44a3aea72fb7ab0"),
    ('2/messages.golden', 28990, "d1337743e09700875472c564d5d2bb423101d4489d1da699932c3df578162e0f"),
    ('2/output.bin', 14445, "61f30a5f5c56699f2c46533ef18bb27f973c81a73615958b4ee7a7854dcbdd60"),
    ('LICENSE', 1050, "cdf153f8e94703f8593ebd59268a6dd717cc7ab16f0fe0838537a0bce175ccdc"),
)


# ---------------------------------------------------------------------------------------------------------------
# The registry.
# ---------------------------------------------------------------------------------------------------------------

DATASETS: dict[str, DatasetInfo] = {
    "broad": DatasetInfo(
        name="broad",
        repository="dlaidig/broad",
        commit="7e2f8189bb4a3ac91eae32c69b6bc87f08a6e2ad",
        upstream_folder="data_mat",
        licence="CC-BY-4.0",
        citation=(
            "Laidig D., Caruso M., Cereatti A., Seel T., \"BROAD - A Benchmark for Robust Inertial Orientation "
            "Estimation\", Data 6(7):72, 2021, doi:10.3390/data6070072"
        ),
        description=(
            "BROAD benchmark, 20 of its 39 trials (MATLAB .mat): IMU gyr/acc/mag at 285.714 Hz beside optical "
            "ground-truth orientation; validates orientation filters"
        ),
        files=_files(_BROAD_FILES, {"": "data_mat/", "LICENSE": "LICENSE"}),
        layout=("[0-9][0-9]_*.mat", "[0-9][0-9]_*.hdf5"),
        layout_description="one file per trial, NN_<group>_<description>.mat (or .hdf5)",
    ),
    "imucal": DatasetInfo(
        name="imucal",
        repository="mad-lab-fau/imucal",
        commit="8716e4c",
        upstream_folder="example_data",
        licence="MIT",
        citation=(
            "Küderle A., Roth N., Richer R., Eskofier B., \"imucal - A Python library to calibrate 6 DOF IMUs\", "
            "doi:10.5281/zenodo.5639238 (example data of the imucal repository)"
        ),
        description=(
            "a real uncalibrated low-cost IMU (NilsPod) Ferraris session: six static faces and a 360 deg turn "
            "about each axis; validates six-position accelerometer and gyroscope calibration"
        ),
        files=_files(_IMUCAL_FILES, {"": "example_data/", "LICENSE": "LICENSE"}),
        layout=("*.csv",),
        layout_description="session tables <name>.csv (with <name>_list.json)",
    ),
    "tyrex": DatasetInfo(
        name="tyrex",
        repository="tyrex-team/benchmarks-attitude-smartphones",
        commit="8ad1100",
        upstream_folder="datasets",
        licence="CeCILL-2.1",
        citation=(
            "Michel T., Genevès P., Fourati H., Layaïda N., \"On Attitude Estimation with Smartphones\", "
            "IEEE International Conference on Pervasive Computing and Communications (PerCom), 2017"
        ),
        description=(
            "10 of 126 recordings (8 Nexus 5 on Android, 2 iPhone 4S on iOS; held in front, phoning, in a pocket, "
            "swinging; with and without magnetic disturbance) and 3 Nexus 5 calibration sessions: raw phone sensors "
            "beside a Qualisys rigid body; validates smartphone import and filters"
        ),
        files=_files(_TYREX_FILES, {"": "datasets/", "LICENCE": "LICENCE", "UPSTREAM_README.md": "README.md"}),
        layout=("android/*/accelerometer.txt", "ios/*/accelerometer.txt", "qualisys/*.mat"),
        layout_description=("android/<recording>/ and ios/<recording>/ folders of sensor text files "
                            "(accelerometer.txt, ...), qualisys/<recording>.mat"),
    ),
    "wise": DatasetInfo(
        name="wise",
        repository="rashwinr/WISE",
        commit="535a8ad",
        upstream_folder="matlab/kinect+imudata",
        licence="Apache-2.0",
        citation=(
            "Rajkumar A., Vulpi F., Bethi S. R., Wazir H. K., Raghavan P., Kapila V., \"Wearable Inertial "
            "Sensors for Range of Motion Assessment\", IEEE Sensors Journal 20(7), 2020; data of the WISE "
            "repository (rashwinr/WISE)"
        ),
        description=(
            "10 subjects, 10 shoulder/elbow exercises each: IMU-jacket (BNO055) joint angles beside Kinect v2 "
            "angles, with per-repetition peak tables; validates range of motion and test-retest"
        ),
        files=_files(_WISE_FILES, {"": "matlab/kinect+imudata/", "LICENSE": "LICENSE"}),
        layout=("*/*_WISE+KINECT_*.txt", "*/*_true.txt"),
        layout_description=("one folder per subject, <subject>/<subject>_WISE+KINECT_testing_<date time>_"
                            "<exercise>.txt (and <subject>_true.txt peak tables)"),
    ),
    "xsens-mtmanager": DatasetInfo(
        name="xsens-mtmanager",
        repository="thomas-haslwanter/scikit-kinematics",
        commit="14bed21",
        upstream_folder="tests/data",
        licence="BSD-3-Clause",
        citation="Haslwanter T., scikit-kinematics (test data), https://github.com/thomas-haslwanter/scikit-kinematics",
        description=(
            "Xsens MT Manager text exports (50 Hz and 120 Hz): calibrated acc/gyr/mag and the Xsens "
            "quaternion; validates the Xsens import and the on-board orientation as a reference"
        ),
        files=_files(_XSENS_MTMANAGER_FILES, {"": "tests/data/", "LICENSE": "LICENSE.txt"}),
        layout=("*.txt",),
        layout_description="MT Manager text exports <name>.txt",
    ),
    "xsens-xbus": DatasetInfo(
        name="xsens-xbus",
        repository="einride/xsens-go",
        commit="cab43081c6079641d7196dcb298e6c5a9fd09689",
        upstream_folder="testdata",
        licence="MIT",
        citation="Einride AB, xsens-go (test data captured from an Xsens MTi-300), https://github.com/einride/xsens-go",
        description=(
            "real Xbus byte streams from an MTi-300 (MTData2) with the frames a reference decoder split them "
            "into; validates Xbus framing, checksum and resynchronisation"
        ),
        files=_files(_XSENS_XBUS_FILES, {"": "testdata/", "LICENSE": "LICENSE"}),
        layout=("*/output.bin",),
        layout_description="capture folders <n>/output.bin (with <n>/messages.golden)",
    ),
}
"""limbkit's name -> :class:`DatasetInfo`."""


# ---------------------------------------------------------------------------------------------------------------
# Resolution.
# ---------------------------------------------------------------------------------------------------------------


def find_repo_root(start: Path | str | None = None) -> Path | None:
    """The nearest folder at or above ``start`` (default: the working directory) holding a ``pyproject.toml``."""
    folder = Path(start if start is not None else Path.cwd()).resolve()
    for candidate in (folder, *folder.parents):
        if (candidate / "pyproject.toml").is_file():
            return candidate
    return None


def _repo_roots() -> list[Path]:
    """Repositories to look in: the one holding the imported package (an in-tree or editable install), then the
    one around the working directory."""
    roots = []
    package_root = Path(__file__).resolve().parents[1]
    if (package_root / "pyproject.toml").is_file():
        roots.append(package_root)
    cwd_root = find_repo_root()
    if cwd_root is not None and cwd_root not in roots:
        roots.append(cwd_root)
    return roots


def dataset_info(name: str) -> DatasetInfo:
    """The registry entry for ``name``; an unknown name raises ``KeyError`` listing the known ones."""
    try:
        return DATASETS[name]
    except KeyError:
        raise KeyError(f"unknown dataset {name!r}; known: {', '.join(DATASETS)}") from None


def missing_files(name: str, root: Path | str) -> list[str]:
    """The dataset's files that do not exist below ``root`` (existence only; see :func:`verify`)."""
    root = Path(root)
    return [f.path for f in dataset_info(name).files if not (root / f.path).is_file()]


def candidate_folders(name: str, path: Path | str | None = None, *,
                      repo: Path | str | None = None) -> list[tuple[str, Path | None]]:
    """The folders :func:`resolve` tries, in order, as ``(label, folder or None when not applicable)``.

    Parameters
    ----------
    name : str
        Dataset name.
    path : path, optional
        The caller's explicit folder.
    repo : path, optional
        Repository root to use instead of the automatic ones (tests, unusual layouts).
    """
    dataset_info(name)
    candidates: list[tuple[str, Path | None]] = [("explicit path", Path(path) if path is not None else None)]
    env = os.environ.get(DATA_ENV_VAR)
    candidates.append((f"${DATA_ENV_VAR}/{name}", Path(env) / name if env else None))
    roots = [Path(repo)] if repo is not None else _repo_roots()
    if not roots:
        candidates.append(("a repository (pyproject.toml) above the package or the working directory", None))
    for root in roots:
        candidates.append(("repository data/external", root / "data" / "external" / name))
        candidates.append(("shared data beside the repository", root.parent / "shared" / "data" / name))
    return candidates


def how_to_get(name: str) -> str:
    """Instructions for obtaining a dataset: the fetch command, the upstream URL, licence and citation."""
    info = dataset_info(name)
    return (
        f"Get it with `limbkit fetch-data {name}` ({info.total_bytes / 1e6:.1f} MB from {info.homepage} into "
        f"data/external/{name}/), or point ${DATA_ENV_VAR} at a folder holding {name}/.\n"
        f"Licence: {info.licence}. Please cite: {info.citation}."
    )


@dataclass(frozen=True)
class DatasetCopy:
    """A copy of a dataset as :func:`resolve_copy` found and checked it.

    Attributes
    ----------
    name : str
        Dataset name.
    path : pathlib.Path
        The folder.
    source : str
        Where it was found: ``"explicit path"``, ``"$LIMBKIT_DATA/<name>"``, ``"repository data/external"`` or
        ``"shared data beside the repository"``.
    checked : tuple of str
        Registered files present, each with its registered size and SHA-256.
    absent : tuple of str
        Registered files not present.
    unregistered : tuple of str
        Files present that the registry does not list (hidden files and download leftovers ``*.part`` aside);
        they are analysed like the others, but nobody has checked them.
    """

    name: str
    path: Path
    source: str
    checked: tuple[str, ...]
    absent: tuple[str, ...]
    unregistered: tuple[str, ...]

    @property
    def is_registered_copy(self) -> bool:
        """Every registered file present and checked, and nothing else."""
        return not self.absent and not self.unregistered

    @property
    def complete(self) -> bool:
        """Every registered file present and checked (other files may be present too)."""
        return not self.absent

    def note(self) -> str:
        """One paragraph: what this copy is; says plainly when it is not the registered copy."""
        info = dataset_info(self.name)
        total = len(info.files)
        if self.is_registered_copy:
            return (f"{self.name} at {self.path} ({self.source}): the registered copy, all {total} files checked "
                    f"(SHA-256; {info.repository} @ {info.commit}).")
        extra = ""
        if self.unregistered:
            shown = ", ".join(self.unregistered[:3])
            more = f" and {len(self.unregistered) - 3} more" if len(self.unregistered) > 3 else ""
            extra = (f"{len(self.unregistered)} files not in the registry, analysed as found and checked by nobody "
                     f"({shown}{more})")
        if self.complete:
            return (f"{self.name} at {self.path} ({self.source}) holds the registered copy (all {total} files "
                    f"checked, SHA-256) and more: {extra}. Results that include those files are results on this "
                    "copy, not limbkit's published numbers.")
        parts = [f"{len(self.checked)} of its {total} registered files present and checked (SHA-256)",
                 f"{len(self.absent)} absent (e.g. {self.absent[0]})"] + ([extra] if extra else [])
        return (f"{self.name} at {self.path} ({self.source}) is NOT the registered copy: " + "; ".join(parts)
                + ". Results on it are results on this copy, not limbkit's published numbers.")


_SHA256_CACHE: dict[tuple[str, int, int], str] = {}


def _cached_sha256(path: Path) -> str:
    """SHA-256 of a file, remembered by (path, size, modification time) so a copy is hashed once per process."""
    stat = path.stat()
    key = (str(path.resolve()), stat.st_size, stat.st_mtime_ns)
    if key not in _SHA256_CACHE:
        _SHA256_CACHE[key] = sha256_file(path)
    return _SHA256_CACHE[key]


def _is_listed_file(relative: str) -> bool:
    """Whether a file below a dataset folder counts (hidden files, download leftovers and caches do not)."""
    parts = relative.split("/")
    return not any(part.startswith(".") or part == "__pycache__" for part in parts) and not relative.endswith(".part")


def _layout_files(info: DatasetInfo, folder: Path) -> list[str]:
    """Files below ``folder`` matching the dataset's layout patterns, relative, sorted."""
    found = set()
    for pattern in info.layout:
        for match in folder.glob(pattern):
            if match.is_file():
                relative = match.relative_to(folder).as_posix()
                if _is_listed_file(relative):
                    found.add(relative)
    return sorted(found)


def _expected_layout(info: DatasetInfo) -> str:
    example = next((f.path for f in info.files if any(Path(f.path).match(p) for p in info.layout)),
                   info.files[0].path if info.files else "")
    layout = f"{info.layout_description} " if info.layout_description else ""
    return f"expected the {info.name} layout: {layout}(e.g. {example})"


def inspect_copy(name: str, folder: Path | str, source: str = "explicit path") -> DatasetCopy:
    """Check a folder as a copy of dataset ``name``: registered files against the registry, the rest listed.

    Parameters
    ----------
    name : str
        Dataset name.
    folder : path
        The folder (must exist).
    source : str
        Where it was found, for the messages.

    Returns
    -------
    DatasetCopy

    Raises
    ------
    DatasetCopyError
        A registered file present in ``folder`` has another size or SHA-256 than registered (names the file and
        both values).
    DatasetNotFound
        ``folder`` does not exist, or holds neither a registered file nor a file of the dataset's layout (the
        message names the layout expected).
    """
    info = dataset_info(name)
    folder = Path(folder)
    if not folder.is_dir():
        raise DatasetNotFound(f"dataset {name!r}: {source} {folder} does not exist.\n" + how_to_get(name))
    registered = {f.path: f for f in info.files}
    checked, absent = [], []
    for entry in info.files:
        target = folder / entry.path
        if not target.is_file():
            absent.append(entry.path)
            continue
        size = target.stat().st_size
        if size != entry.size_bytes:
            raise DatasetCopyError(f"{target}: {size} B, but the registered {name} file {entry.path} has "
                                   f"{entry.size_bytes} B ({info.repository} @ {info.commit}); it is another "
                                   "version of the file: restore it (`limbkit fetch-data "
                                   f"{name} --dest {folder}`) or give it another name")
        sha256 = _cached_sha256(target)
        if sha256 != entry.sha256:
            raise DatasetCopyError(f"{target}: SHA-256 {sha256}, but the registered {name} file {entry.path} has "
                                   f"{entry.sha256} ({info.repository} @ {info.commit}); it is another version of "
                                   f"the file: restore it (`limbkit fetch-data {name} --dest {folder}`) or give it "
                                   "another name")
        checked.append(entry.path)
    unregistered = []
    for item in folder.rglob("*"):
        if item.is_file():
            relative = item.relative_to(folder).as_posix()
            if relative not in registered and _is_listed_file(relative):
                unregistered.append(relative)
    unregistered.sort()
    if not checked and not _layout_files(info, folder):
        found = f"{len(unregistered)} other files (e.g. {unregistered[0]})" if unregistered else "no files"
        raise DatasetNotFound(f"dataset {name!r}: {source} {folder} holds none of the {name} files ({found}); "
                              f"{_expected_layout(info)}.\n" + how_to_get(name))
    return DatasetCopy(name=name, path=folder, source=source, checked=tuple(checked), absent=tuple(absent),
                       unregistered=tuple(unregistered))


def resolve_copy(name: str, path: Path | str | None = None, *, repo: Path | str | None = None,
                 warn: bool = True, _stacklevel: int = 2) -> DatasetCopy:
    """The copy of dataset ``name`` to use, checked (see the module docstring for the rule).

    Tries, in order: ``path``, ``$LIMBKIT_DATA/<name>``, ``<repository>/data/external/<name>``,
    ``<repository>/../shared/data/<name>``.

    * ``path`` and ``$LIMBKIT_DATA/<name>``: the first that exists is used, whatever it holds of the dataset
      (:func:`inspect_copy`: registered files present are checked, others listed; a folder holding nothing of the
      layout is an error). When ``path`` is given but unusable, that is an error: a researcher who names a folder
      is never given another copy instead.
    * ``$LIMBKIT_DATA`` set without a ``<name>`` folder: a :class:`DatasetFallbackWarning` naming that folder and
      the copy used instead.
    * ``data/external/<name>`` and ``../shared/data/<name>`` count only when they hold every registered file.

    A copy that is not the registered copy (:attr:`DatasetCopy.is_registered_copy` false) raises a
    :class:`DatasetCopyWarning` with :meth:`DatasetCopy.note` (unless ``warn`` is false).

    Raises
    ------
    DatasetNotFound
        No usable copy; with every place looked, why it did not qualify, and how to get the dataset.
    DatasetCopyError
        A registered file of the copy is altered (names the file).
    KeyError
        For an unknown dataset name.
    """
    looked = []
    env_missing = None
    for label, folder in candidate_folders(name, path, repo=repo):
        if folder is None:
            reason = "not set" if label.startswith("$") else "not given" if label == "explicit path" else "none found"
            looked.append(f"  - {label}: {reason}")
            continue
        user_named = label == "explicit path" or label.startswith("$")
        if not folder.is_dir():
            if label == "explicit path":
                raise DatasetNotFound(f"dataset {name!r}: the explicit path {folder} does not exist.\n"
                                      + how_to_get(name))
            if label.startswith("$"):
                env_missing = folder
            looked.append(f"  - {label}: {folder}: does not exist")
            continue
        if user_named:
            copy = inspect_copy(name, folder, source=label)
        else:
            missing = missing_files(name, folder)
            if missing:
                total = len(dataset_info(name).files)
                looked.append(f"  - {label}: {folder}: {len(missing)} of {total} files missing (e.g. {missing[0]})")
                continue
            copy = inspect_copy(name, folder, source=label)
        if env_missing is not None:
            warnings.warn(f"${DATA_ENV_VAR} is set, but {env_missing} does not exist: {name} is taken from "
                          f"{copy.path} ({copy.source}) instead. Put your copy at {env_missing} to use it.",
                          DatasetFallbackWarning, stacklevel=_stacklevel)
        if warn and not copy.is_registered_copy:
            warnings.warn(copy.note(), DatasetCopyWarning, stacklevel=_stacklevel)
        return copy
    raise DatasetNotFound(f"dataset {name!r} not found. Looked in:\n" + "\n".join(looked) + "\n" + how_to_get(name))


def resolve(name: str, path: Path | str | None = None, *, repo: Path | str | None = None) -> Path:
    """The folder holding dataset ``name``: :func:`resolve_copy` (same rule, checks and warnings), its path.

    Parameters
    ----------
    name : str
        Dataset name (a key of :data:`DATASETS`).
    path : path, optional
        An explicit folder. If it is given but unusable, that is an error: a researcher who names a folder
        must never be given another copy instead.
    repo : path, optional
        Repository root to use instead of the automatic ones.

    Returns
    -------
    pathlib.Path

    Raises
    ------
    DatasetNotFound, DatasetCopyError, KeyError
        See :func:`resolve_copy`.
    """
    return resolve_copy(name, path, repo=repo, _stacklevel=3).path


def require(name: str, path: Path | str | None = None) -> Path:
    """:func:`resolve` for notebooks and scripts: the folder, or :class:`DatasetNotFound` saying how to get it."""
    return resolve(name, path)


def pytest_skip_if_missing(name: str, path: Path | str | None = None) -> Path:
    """:func:`resolve`, or skip the calling test with the :class:`DatasetNotFound` message."""
    try:
        return resolve(name, path)
    except DatasetNotFound as exc:
        import pytest

        pytest.skip(str(exc))


# ---------------------------------------------------------------------------------------------------------------
# Verification and download.
# ---------------------------------------------------------------------------------------------------------------


def _problem(root: Path, entry: DatasetFile) -> str | None:
    """Why ``root/entry.path`` is not the registered file, or None when it is."""
    target = root / entry.path
    if not target.is_file():
        return f"{entry.path}: missing"
    size = target.stat().st_size
    if size != entry.size_bytes:
        return f"{entry.path}: size {size} B, expected {entry.size_bytes} B"
    sha256 = sha256_file(target)
    if sha256 != entry.sha256:
        return f"{entry.path}: SHA-256 {sha256}, expected {entry.sha256}"
    return None


def verify(name: str, root: Path | str) -> list[str]:
    """Check a copy of dataset ``name`` below ``root`` against the registry.

    Returns
    -------
    list of str
        One line per problem (missing file, size mismatch, SHA-256 mismatch), each starting with the file's path;
        empty when the copy is exact. Files not in the registry are ignored.
    """
    root = Path(root)
    return [p for entry in dataset_info(name).files if (p := _problem(root, entry)) is not None]


def _open(opener: Callable, url: str, timeout_s: float = _DOWNLOAD_TIMEOUT_S):
    # The standard opener gets a timeout so a stalled server cannot hang a download forever; a test's fake
    # opener is called with the URL only.
    if opener is urllib.request.urlopen:
        return opener(url, timeout=timeout_s)
    return opener(url)


def _reason(exc: BaseException) -> str:
    """An exception as one line with its kind (``IncompleteRead``'s text alone says little)."""
    text = " ".join(str(exc).split())
    return f"{type(exc).__name__}: {text}" if text else type(exc).__name__


def _download(info: DatasetInfo, entry: DatasetFile, target: Path, url: str, opener: Callable, bar,
              deadline: tuple[float, float] | None = None) -> None:
    """Download ``url`` to ``target`` through a temporary file in the same folder, checking size and SHA-256
    before the atomic rename; on any failure the temporary file is removed.

    ``deadline`` is ``(time.monotonic() limit, the limit in s as given)``: passing it is a
    :class:`DatasetDownloadError`, checked before the request and between reads."""
    target.parent.mkdir(parents=True, exist_ok=True)
    handle = tempfile.NamedTemporaryFile(dir=target.parent, prefix=f".{target.name}.", suffix=".part", delete=False)
    temporary = Path(handle.name)
    try:
        digest = hashlib.sha256()
        received = 0

        def check_deadline() -> float:
            if deadline is None:
                return _DOWNLOAD_TIMEOUT_S
            remaining = deadline[0] - time.monotonic()
            if remaining <= 0:
                raise DatasetDownloadError(
                    f"{info.name}: downloading {entry.path} from {url} passed the deadline of {deadline[1]:g} s "
                    f"({received} of {entry.size_bytes} B of this file received); run 'limbkit fetch-data "
                    f"{info.name}' again (files already verified are kept) or give a longer --deadline")
            return min(_DOWNLOAD_TIMEOUT_S, remaining)

        with handle:
            try:
                with _open(opener, url, check_deadline()) as response:
                    # Read one byte more than expected at most: enough to know the file is too long.
                    while received <= entry.size_bytes:
                        check_deadline()
                        chunk = response.read(_CHUNK_BYTES)
                        if not chunk:
                            break
                        handle.write(chunk)
                        digest.update(chunk)
                        received += len(chunk)
                        bar.update(len(chunk))
                check_deadline()
            except DatasetDownloadError:
                raise
            except _DOWNLOAD_ERRORS as exc:
                raise DatasetDownloadError(f"{info.name}: could not download {entry.path} from {url}: "
                                           f"{_reason(exc)}") from exc
        sha256 = digest.hexdigest()
        if received != entry.size_bytes or sha256 != entry.sha256:
            size_note = "" if received == entry.size_bytes else (
                f"; received {received}{'+' if received > entry.size_bytes else ''} B, expected {entry.size_bytes} B")
            raise DatasetChecksumError(
                f"{info.name}: {entry.path} downloaded from {url} has SHA-256 {sha256}, expected {entry.sha256}"
                f"{size_note}; the download was deleted"
            )
        os.replace(temporary, target)
    finally:
        if temporary.exists():
            temporary.unlink()


def _remove_stale_parts(info: DatasetInfo, dest: Path) -> list[Path]:
    """Remove the temporary ``.<name>.*.part`` files of this dataset's files that a killed fetch left.

    Called with the folder locked, so no other fetch of this folder is writing; a file modified since this process
    started is kept all the same (a fetch that does not lock, of an older limbkit, may still be writing it).
    """
    removed = []
    for entry in info.files:
        target = dest / entry.path
        if not target.parent.is_dir():
            continue
        for part in target.parent.glob(f".{target.name}.*.part"):
            try:
                if part.is_file() and part.stat().st_mtime < _PROCESS_START:
                    part.unlink()
                    removed.append(part)
            except FileNotFoundError:  # removed meanwhile
                continue
    return removed


def fetch(name: str, dest: Path | str | None = None, *, progress: bool = True,
          opener: Callable = urllib.request.urlopen, base_url: str | None = None,
          deadline_s: float = DOWNLOAD_DEADLINE_S) -> Path:
    """Download dataset ``name`` and verify every file.

    Files already present with the registered size and SHA-256 are skipped; every other file is downloaded to a
    temporary file beside its target, checked, then renamed into place (so an interrupted download never leaves
    a file that looks complete). Temporary files that a killed fetch left behind are removed first. Concurrent
    fetches into one folder take turns.

    Parameters
    ----------
    name : str
        Dataset name.
    dest : path, optional
        Folder to hold the dataset's files (default ``<repository>/data/external/<name>``).
    progress : bool
        Show a progress bar in bytes.
    opener : callable
        ``opener(url)`` returns a readable binary context manager; ``urllib.request.urlopen`` by default (any
        object with ``read(n)`` and ``with`` support serves for tests).
    base_url : str, optional
        A mirror: files are fetched from ``base_url/<upstream path>`` instead of raw.githubusercontent.com.
    deadline_s : float
        Longest time the whole fetch may take, s (default :data:`DOWNLOAD_DEADLINE_S`); files verified before
        it passes are kept.

    Returns
    -------
    pathlib.Path
        The dataset folder.

    Raises
    ------
    DatasetChecksumError
        A download does not match the registry: names the file and both hashes; the bad file is deleted.
    DatasetDownloadError
        A file could not be downloaded (a failed request, a malformed or cut reply, a timeout, the deadline
        passed): one line naming the file and URL.
    """
    info = dataset_info(name)
    if not deadline_s > 0:
        raise ValueError(f"deadline_s must be positive, got {deadline_s}")
    deadline = (time.monotonic() + deadline_s, deadline_s)
    if dest is None:
        roots = _repo_roots()
        if not roots:
            raise DatasetDownloadError(
                f"{name}: no repository (pyproject.toml) found above the package or the working directory; "
                "give a destination folder")
        dest = roots[0] / "data" / "external" / name
    dest = Path(dest)
    dest.mkdir(parents=True, exist_ok=True)

    from tqdm import tqdm

    with FolderLock(dest):
        _remove_stale_parts(info, dest)
        todo = [entry for entry in info.files if _problem(dest, entry) is not None]
        with tqdm(total=sum(e.size_bytes for e in todo), unit="B", unit_scale=True, unit_divisor=1024,
                  desc=f"{name}", disable=not progress) as bar:
            for entry in todo:
                bar.set_postfix_str(entry.path, refresh=False)
                _download(info, entry, dest / entry.path, info.url(entry, base_url), opener, bar, deadline)
    return dest


# ---------------------------------------------------------------------------------------------------------------
# WISE (rashwinr/WISE): IMU-jacket and Kinect joint angles, and the per-repetition peak tables.
# ---------------------------------------------------------------------------------------------------------------
#
# The column mapping. Every trial file starts with a header of 19 names (Timestamp, then Kinect/IMU pairs for
# shoulder flexion, abduction and rotation and for the elbow, per side, with an extra "IMU_<side>Elbow_Pro.-Sup."
# after each elbow pair), but every data row of the published files has 17 fields. The rows are the header
# WITHOUT the two pronation/supination names: time, then (Kinect, IMU) for left shoulder flexion, abduction,
# internal/external rotation and elbow flexion, then the same for the right side. Evidence:
#   1. limbkit's segmentation of the columns read this way finds all 624 repetitions tabulated in the nine
#      `<subject>_true.txt` tables, their Kinect peaks within 4e-5 deg (the tables print 4-5 digits) and their
#      IMU peaks within 1 deg for 621 (99.5 %); read by the header's names, every right-side angle is the field
#      one place to its left, none of the 184 tabulated right-shoulder repetitions is reproduced, and the right
#      elbow's IMU angle (the 18th name) does not exist.
#   2. The missing-value code 666 occurs only in fields 6-7 and 14-15, i.e. in both systems' shoulder rotation
#      for each side under this mapping (the rotation is computed only in some arm postures); under the header's
#      names the right side's 666 would straddle "IMU abduction" and "Kinect rotation".
#   3. The WISE recording script writes 17 values per row in this order (`final_routine.m`, one `fprintf` of
#      17 fields per sample), while the function that opens the file (`TitleUpdate_red.m`) writes the 19 names.

WISE_MISSING_VALUE = 666.0
"""The value the WISE recorder writes when an angle is not available."""

_WISE_JOINTS = (
    ("Shoulder_Ext.-Flex.", "shoulder_flexion"),
    ("Shoulder_Abd.-Add.", "shoulder_abduction"),
    ("Shoulder_Int.-Ext.", "shoulder_rotation"),
    ("Elbow_Ext.-Flex.", "elbow_flexion"),
)


def _wise_layouts() -> tuple[tuple[str, ...], tuple[str, ...], tuple[str, ...], tuple[str, ...]]:
    """(header names, header columns, row names, row columns) of the WISE files."""
    header_names, header_columns, row_names, row_columns = ["Timestamp"], ["time"], ["Timestamp"], ["time"]
    for side, side_name in (("Left", "left"), ("Right", "right")):
        for file_name, column in _WISE_JOINTS:
            for system in ("Kinect", "IMU"):
                name = f"{system}_{side}{file_name}"
                header_names.append(name)
                header_columns.append(f"{system.lower()}_{side_name}_{column}")
                row_names.append(name)
                row_columns.append(f"{system.lower()}_{side_name}_{column}")
        header_names.append(f"IMU_{side}Elbow_Pro.-Sup.")
        header_columns.append(f"imu_{side_name}_forearm_pronation")
    return tuple(header_names), tuple(header_columns), tuple(row_names), tuple(row_columns)


WISE_HEADER, _WISE_HEADER_COLUMNS, WISE_ROW_FIELDS, WISE_COLUMNS = _wise_layouts()
"""``WISE_HEADER``: the 19 names of the files' first line. ``WISE_ROW_FIELDS``: the 17 fields every data row
actually holds (the header without the two pronation/supination names). ``WISE_COLUMNS``: limbkit's names of
those 17 fields (``time`` in s, then ``<system>_<side>_<joint>_<motion>`` in deg, e.g. ``imu_left_elbow_flexion``);
the columns of :func:`load_wise_trial`."""

WISE_EXERCISES: dict[str, tuple[str, str]] = {
    "lef": ("left_shoulder_flexion", "left shoulder flexion-extension"),
    "lbd": ("left_shoulder_abduction", "left shoulder abduction-adduction"),
    "lelb": ("left_elbow_flexion", "left elbow flexion-extension, upper arm by the side"),
    "lelb1": ("left_elbow_flexion", "left elbow flexion-extension with the shoulder abducted (about 90 deg)"),
    "lie": ("left_shoulder_rotation", "left shoulder internal-external rotation"),
    "ref": ("right_shoulder_flexion", "right shoulder flexion-extension"),
    "rbd": ("right_shoulder_abduction", "right shoulder abduction-adduction"),
    "relb": ("right_elbow_flexion", "right elbow flexion-extension, upper arm by the side"),
    "relb1": ("right_elbow_flexion", "right elbow flexion-extension with the shoulder abducted (about 90 deg)"),
    "rie": ("right_shoulder_rotation", "right shoulder internal-external rotation"),
}
"""Exercise code (file-name suffix) -> (joint column stem: ``kinect_<stem>`` and ``imu_<stem>``, description).
The ``1`` elbow trials are not plain repeats: the shoulder abduction columns show the arm raised to about 90 deg
(the WISE analysis scripts title them "with abduction")."""


@dataclass(frozen=True)
class DroppedRow:
    """A line of a data file that was not loaded: 1-based line number, number of fields, and why."""

    line: int
    fields: int
    reason: str


@dataclass(frozen=True)
class LoadReport:
    """What a loader kept, dropped and replaced.

    Attributes
    ----------
    path : str
        The file.
    layout : str
        The column mapping used, in words.
    header_fields, row_fields : int
        Names in the header; fields of the rows that were loaded.
    lines_read : int
        Data lines after the header (blank lines included).
    rows_loaded : int
        Rows in the returned table.
    dropped : tuple of DroppedRow
        Every line not loaded, with its reason.
    missing_values : dict
        Column -> number of values that were the missing-value code (666) and are NaN in the table.
    notes : tuple of str
        Anything else worth knowing (non-increasing time stamps, lines of other kinds that were skipped).
    """

    path: str
    layout: str
    header_fields: int
    row_fields: int
    lines_read: int
    rows_loaded: int
    dropped: tuple[DroppedRow, ...]
    missing_values: dict[str, int]
    notes: tuple[str, ...] = ()

    @property
    def n_missing(self) -> int:
        """Total number of missing values set to NaN."""
        return sum(self.missing_values.values())

    def summary(self) -> str:
        """One paragraph for a notebook or a log."""
        name = Path(self.path).name
        lines = [f"{name}: {self.rows_loaded} of {self.lines_read} data lines loaded ({self.layout})"]
        if self.dropped:
            shown = ", ".join(f"line {d.line} ({d.reason})" for d in self.dropped[:5])
            more = f" and {len(self.dropped) - 5} more" if len(self.dropped) > 5 else ""
            lines.append(f"dropped {len(self.dropped)}: {shown}{more}")
        missing = {k: v for k, v in self.missing_values.items() if v}
        if missing:
            lines.append("missing (666 -> NaN): " + ", ".join(f"{k} {v}" for k, v in missing.items()))
        lines.extend(self.notes)
        return "; ".join(lines)


def _read_lines(path: Path) -> list[str]:
    try:
        return path.read_text(encoding="utf-8", errors="strict").splitlines()
    except UnicodeDecodeError as exc:
        raise ValueError(f"{path}: not a text file (byte {exc.start} is not UTF-8)") from None


def load_wise_trial(path: Path | str):
    """Read one WISE trial file into a table of joint angles (deg) indexed by time (s).

    The header's 19 names and the rows' 17 fields disagree in every published file; rows are read by the true
    17-field mapping (see :data:`WISE_ROW_FIELDS` and the evidence in the comment above it). A row with the
    header's 19 fields (pronation/supination included) is read by the header's names. Any other row is
    dropped and reported rather than shifted; a field that is not a number drops its row too. ``666`` (the
    recorder's missing-value code) becomes NaN and is counted per column. Values are not otherwise altered
    (e.g. elbow angles of 200 deg and more, an IMU angle wrap, are kept; the analysis decides).

    Parameters
    ----------
    path : path
        A ``<subject>_WISE+KINECT_testing_<date time>_<exercise>.txt`` file.

    Returns
    -------
    samples : pandas.DataFrame
        Index ``time`` (s, as recorded, from the start of the trial); columns :data:`WISE_COLUMNS` without
        ``time`` (plus ``imu_<side>_forearm_pronation`` when any row carries them), float64, deg.
    report : LoadReport

    Raises
    ------
    FileNotFoundError
        The file does not exist.
    ValueError
        The file is empty, not text, or its first line is not the WISE header (names the line and the first
        unexpected name).
    """
    import numpy as np
    import pandas as pd

    path = Path(path)
    if not path.is_file():
        raise FileNotFoundError(f"WISE trial file not found: {path}")
    lines = _read_lines(path)
    if not lines:
        raise ValueError(f"{path}: empty file, expected the WISE header on line 1")
    header = [name.strip() for name in lines[0].lstrip("\ufeff").split(",")]
    if tuple(header) != WISE_HEADER:
        position = next((i for i, (a, b) in enumerate(zip(header, WISE_HEADER)) if a != b),
                        min(len(header), len(WISE_HEADER)))
        found = header[position] if position < len(header) else "<end of line>"
        expected = WISE_HEADER[position] if position < len(WISE_HEADER) else "<end of line>"
        raise ValueError(f"{path}, line 1: not a WISE trial header: field {position + 1} is {found!r}, expected "
                         f"{expected!r} ({len(header)} names, expected {len(WISE_HEADER)})")
    layouts = {len(WISE_ROW_FIELDS): WISE_COLUMNS, len(WISE_HEADER): _WISE_HEADER_COLUMNS}
    rows: dict[int, list[list[float]]] = {n: [] for n in layouts}
    row_lines: dict[int, list[int]] = {n: [] for n in layouts}
    dropped: list[DroppedRow] = []
    for number, line in enumerate(lines[1:], start=2):
        text = line.strip()
        if not text:
            dropped.append(DroppedRow(number, 0, "empty line"))
            continue
        fields = text.split(",")
        if len(fields) not in layouts:
            dropped.append(DroppedRow(number, len(fields), f"{len(fields)} fields, expected {len(WISE_ROW_FIELDS)} "
                                                           f"(or the header's {len(WISE_HEADER)})"))
            continue
        names = layouts[len(fields)]
        try:
            values = [float(v) for v in fields]
        except ValueError:
            bad = next(i for i, v in enumerate(fields) if not _is_number(v))
            dropped.append(DroppedRow(number, len(fields), f"field {bad + 1} ({names[bad]}) is {fields[bad]!r}, "
                                                           "not a number"))
            continue
        rows[len(fields)].append(values)
        row_lines[len(fields)].append(number)

    used = [n for n in layouts if rows[n]]
    columns = list(WISE_COLUMNS[1:])
    if len(WISE_HEADER) in used:
        columns += [c for c in _WISE_HEADER_COLUMNS if c not in WISE_COLUMNS]
    all_columns = ["time", *columns]
    blocks, block_lines = [], []
    for n_fields, names in layouts.items():
        if rows[n_fields]:
            block = np.full((len(rows[n_fields]), len(all_columns)), np.nan)
            block[:, [all_columns.index(c) for c in names]] = np.asarray(rows[n_fields], dtype=float)
            blocks.append(block)
            block_lines.append(np.asarray(row_lines[n_fields], dtype=int))
    values = np.vstack(blocks) if blocks else np.empty((0, len(all_columns)))
    source_lines = np.concatenate(block_lines) if block_lines else np.empty(0, dtype=int)
    order = np.argsort(source_lines, kind="stable")
    values, source_lines = values[order], source_lines[order]
    is_missing = values[:, 1:] == WISE_MISSING_VALUE
    missing = {column: int(count) for column, count in zip(columns, is_missing.sum(axis=0))}
    values[:, 1:][is_missing] = np.nan
    table = pd.DataFrame(values, columns=all_columns)
    table.insert(0, "_line", source_lines)
    notes = []
    times = table["time"].to_numpy(dtype=float)
    steps = np.diff(times)
    if np.any(steps <= 0):
        first = int(np.flatnonzero(steps <= 0)[0])
        notes.append(f"time does not increase at line {int(table['_line'].iloc[first + 1])} "
                     f"({times[first]:g} s -> {times[first + 1]:g} s)")
    samples = table.drop(columns="_line").set_index("time").astype(float)
    samples.index = samples.index.astype(float)
    samples.index.name = "time"
    if used == [len(WISE_ROW_FIELDS)] or not used:
        layout = (f"rows of {len(WISE_ROW_FIELDS)} fields = the header's {len(WISE_HEADER)} names without the two "
                  "IMU pronation/supination names")
    elif used == [len(WISE_HEADER)]:
        layout = f"rows of {len(WISE_HEADER)} fields read by the header's names"
    else:
        layout = (f"mixed: rows of {len(WISE_ROW_FIELDS)} fields (header without pronation/supination) and of "
                  f"{len(WISE_HEADER)} fields (by the header)")
    report = LoadReport(path=str(path), layout=layout, header_fields=len(header),
                        row_fields=len(WISE_ROW_FIELDS) if used != [len(WISE_HEADER)] else len(WISE_HEADER),
                        lines_read=len(lines) - 1, rows_loaded=len(samples), dropped=tuple(dropped),
                        missing_values=missing, notes=tuple(notes))
    return samples, report


def _is_number(text: str) -> bool:
    try:
        float(text)
    except ValueError:
        return False
    return True


def load_wise_peaks(path: Path | str):
    """Read a WISE per-repetition peak table (``<subject>_true.txt``, ``_dtw*.txt``, ``_Mean_*SD.txt`` or
    ``<subject>.txt``).

    Two formats exist. The ``_true``-style tables (written by the WISE authors' ``dataanalysis_individual.m``)
    hold, per exercise, rows ``<exercise>,P<j>,<kinect peak>,<imu peak>,<fifth>``, segment rows
    ``<exercise>,R<j>,<rmse>`` and a summary ``<exercise>,RMSE signal: ,<rmse>,RMSE peaks: ,<rmse>``. The fifth
    field of a ``P`` row is not a difference: it is the negated j-th trough of the smoothed Kinect angle (the
    script's ``findpeaks`` of ``-angle``; limbkit's troughs reproduce it). The ``<subject>.txt`` tables hold
    ``<exercise>,<j>,<kinect peak>,<imu peak>,<rmse of the whole trial>``.

    Parameters
    ----------
    path : path
        The table.

    Returns
    -------
    peaks : pandas.DataFrame
        One row per tabulated repetition: ``exercise``, ``repetition`` (1-based), ``kinect_peak_deg``,
        ``imu_peak_deg``, ``kinect_trough_deg`` (NaN in the ``<subject>.txt`` format), ``signal_rmse_deg`` (the
        table's RMSE between the two systems' angles over the trial, NaN when the table has none).
    report : LoadReport
        Lines not understood are dropped and listed; the segment (``R``) rows are counted in the notes.
    """
    import pandas as pd

    path = Path(path)
    if not path.is_file():
        raise FileNotFoundError(f"WISE peak table not found: {path}")
    lines = _read_lines(path)
    records, dropped, rmse = [], [], {}
    segment_rows = 0
    for number, line in enumerate(lines, start=1):
        text = line.strip()
        if not text:
            dropped.append(DroppedRow(number, 0, "empty line"))
            continue
        fields = [f.strip() for f in text.split(",")]
        exercise, kind = fields[0], fields[1] if len(fields) > 1 else ""
        if kind.startswith("RMSE signal") and len(fields) >= 3 and _is_number(fields[2]):
            rmse[exercise] = float(fields[2])
            continue
        if len(fields) == 3 and kind.startswith("R") and kind[1:].isdigit() and _is_number(fields[2]):
            segment_rows += 1
            continue
        if len(fields) == 5 and all(_is_number(v) for v in fields[2:]):
            if kind.startswith("P") and kind[1:].isdigit():
                records.append((number, exercise, int(kind[1:]), float(fields[2]), float(fields[3]),
                                -float(fields[4]), float("nan")))
                continue
            if kind.isdigit():
                records.append((number, exercise, int(kind), float(fields[2]), float(fields[3]), float("nan"),
                                float(fields[4])))
                continue
        dropped.append(DroppedRow(number, len(fields), "not a peak, segment or summary row"))
    peaks = pd.DataFrame(records, columns=["_line", "exercise", "repetition", "kinect_peak_deg", "imu_peak_deg",
                                           "kinect_trough_deg", "signal_rmse_deg"])
    from_summary = peaks["exercise"].map(rmse)
    peaks["signal_rmse_deg"] = peaks["signal_rmse_deg"].fillna(from_summary)
    peaks = peaks.drop(columns="_line").reset_index(drop=True)
    notes = (f"{segment_rows} segment RMSE rows (R<j>) not returned",) if segment_rows else ()
    report = LoadReport(path=str(path), layout="WISE peak table", header_fields=0, row_fields=5,
                        lines_read=len(lines), rows_loaded=len(peaks), dropped=tuple(dropped),
                        missing_values={}, notes=notes)
    return peaks, report


_WISE_TABLE_SUFFIXES = ("", "_true", "_dtw", "_dtw_normalized", "_Mean_2SD", "_Mean_3SD")
"""File-name endings (after ``<subject>``) of the WISE authors' per-subject result tables."""


@dataclass(frozen=True)
class WiseSurvey:
    """What a WISE folder holds, as :func:`wise_survey` found it.

    Attributes
    ----------
    trials : pandas.DataFrame
        The trial files used: ``subject``, ``exercise``, ``path`` (see :func:`wise_trials`).
    skipped : tuple of (str, str)
        Every folder or file below the root that is neither a trial used nor an expected companion (the licence,
        the authors' result tables), as ``(relative path, reason)``.
    """

    trials: object
    skipped: tuple[tuple[str, str], ...]

    def note(self) -> str:
        """One line per skipped folder or file with the reason; empty when nothing was skipped."""
        if not self.skipped:
            return ""
        lines = [f"WISE: {len(self.skipped)} folder(s)/file(s) skipped, not analysed:"]
        lines += [f"  - {path}: {reason}" for path, reason in self.skipped]
        return "\n".join(lines)


def _wise_trial_name(name: str, subject: str) -> tuple[str | None, str | None]:
    """(exercise, None) for a trial file of ``subject``, else (None, why it is not one); (None, None) for an
    expected companion file (a result table)."""
    stem = name[:-4] if name.endswith(".txt") else None
    if stem is None:
        return None, "not a WISE text file"
    if stem in {f"{subject}{suffix}" for suffix in _WISE_TABLE_SUFFIXES}:
        return None, None
    parts = stem.split("_")
    if len(parts) >= 2 and parts[1] == "WISE+KINECT":
        if parts[0] != subject:
            return None, f"a recording of subject {parts[0]!r}, not of the folder's subject {subject!r}"
        if len(parts) < 5 or parts[2] != "testing":
            kind = parts[2] if len(parts) > 2 else "unnamed"
            return None, f"a WISE+KINECT {kind} recording, not an exercise trial (<subject>_WISE+KINECT_testing_" \
                         "<date time>_<exercise>.txt)"
        return parts[-1], None
    return None, "not a WISE trial (<subject>_WISE+KINECT_testing_<date time>_<exercise>.txt) or result table"


def wise_survey(root: Path | str) -> WiseSurvey:
    """The WISE trial files below ``root`` and everything skipped, with the reason.

    A subject is a folder whose name is a number (the WISE subject ids); other folders (the upstream ``data_old``,
    ``final``, ...) are skipped. In a subject folder, a trial is ``<subject>_WISE+KINECT_testing_<date time>_
    <exercise>.txt``; the authors' result tables (``<subject>.txt``, ``_true``, ``_dtw``, ``_dtw_normalized``,
    ``_Mean_2SD``, ``_Mean_3SD``) are expected companions; any other file is skipped (offset recordings, files of
    another subject, stray files). Where a subject has several recordings of one exercise, the last recorded
    (latest date and time in the name) is used and the others are skipped. Files directly in ``root`` other
    than the licence and read-me files are skipped.

    Raises
    ------
    FileNotFoundError
        ``root`` is not a folder.
    """
    import pandas as pd

    root = Path(root)
    if not root.is_dir():
        raise FileNotFoundError(f"WISE folder not found: {root}")
    rows, skipped = [], []
    for item in sorted(root.iterdir()):
        if item.name.startswith("."):
            continue
        if item.is_file():
            if item.name.upper().startswith(("LICENSE", "LICENCE", "README", "UPSTREAM_README")):
                continue
            skipped.append((item.name, "a file beside the subject folders, not in one"))
            continue
        if not item.name.isdigit():
            skipped.append((f"{item.name}/", "not a subject folder (its name is not a numeric subject id)"))
            continue
        for file in sorted(item.iterdir()):
            if file.name.startswith("."):
                continue
            relative = f"{item.name}/{file.name}"
            if file.is_dir():
                skipped.append((f"{relative}/", "a folder inside a subject folder"))
                continue
            exercise, reason = _wise_trial_name(file.name, item.name)
            if exercise is not None:
                rows.append((item.name, exercise, file))
            elif reason is not None:
                skipped.append((relative, reason))
    table = pd.DataFrame(rows, columns=["subject", "exercise", "path"])
    # Several recordings of one exercise: keep the last recorded (date and time in the name; same format in all).
    def recorded(path: Path) -> tuple:
        parts = path.stem.split("_")
        stamp = parts[3] if len(parts) >= 5 else ""
        try:
            date, clock = stamp.split(" ")
            month, day, year = date.split("-")
            return (year, month, day, clock, path.name)
        except ValueError:
            return ("", "", "", "", path.name)
    keep = []
    for _, group in table.groupby(["subject", "exercise"], sort=False):
        ordered = sorted(group.index, key=lambda i: recorded(table.at[i, "path"]))
        keep.append(ordered[-1])
        for i in ordered[:-1]:
            skipped.append((f"{table.at[i, 'subject']}/{table.at[i, 'path'].name}",
                            f"an earlier recording of {table.at[i, 'exercise']!r}; the last one, "
                            f"{table.at[ordered[-1], 'path'].name}, is used"))
    table = table.loc[sorted(keep)] if keep else table
    order = {code: i for i, code in enumerate(WISE_EXERCISES)}
    table = table.assign(_order=table["exercise"].map(order).fillna(len(order)))
    table = table.sort_values(["subject", "_order"]).drop(columns="_order").reset_index(drop=True)
    return WiseSurvey(trials=table, skipped=tuple(sorted(skipped)))


def wise_trials(root: Path | str, *, log: Callable[[str], None] | None = None):
    """The WISE trial files below ``root`` (a folder holding one folder per subject).

    What :func:`wise_survey` skipped (non-subject folders such as ``data_old``, stray files, offset recordings,
    earlier recordings of an exercise) is never dropped silently: it is logged (logger ``limbkit.datasets``, level
    WARNING), passed to ``log`` when given, and raised as a :class:`DatasetCopyWarning` (so a notebook shows it).

    Returns
    -------
    pandas.DataFrame
        Columns ``subject`` (str), ``exercise`` (the file-name suffix, a key of :data:`WISE_EXERCISES` for the
        published trials), ``path``; sorted by subject (as text) and exercise order of :data:`WISE_EXERCISES`.
        ``table.attrs["skipped"]`` holds the skipped ``(relative path, reason)`` pairs.
    """
    survey = wise_survey(root)
    table = survey.trials
    table.attrs["skipped"] = list(survey.skipped)
    if survey.skipped:
        note = f"{root}: " + survey.note()
        logging.getLogger(__name__).warning(note)
        if log is not None:
            log(note)
        warnings.warn(note, DatasetCopyWarning, stacklevel=2)
    return table


def wise_peak_tables(root: Path | str, trials=None, *, log: Callable[[str], None] | None = None) -> dict:
    """The authors' per-repetition peak tables (``<subject>/<subject>_true.txt``), restricted to what can be
    compared: rows of exercises with a trial file in ``trials`` and a code in :data:`WISE_EXERCISES`.

    Rows left out (an exercise whose trial file is absent, an unknown exercise code) are named with the reason:
    logged (level WARNING), passed to ``log``, and raised as a :class:`DatasetCopyWarning`. Subjects without a
    ``_true`` table are simply absent from the result (not every subject has one).

    Parameters
    ----------
    root : path
        The WISE folder.
    trials : pandas.DataFrame, optional
        :func:`wise_trials` of ``root`` (computed when not given).

    Returns
    -------
    dict
        Subject -> the table of :func:`load_wise_peaks` (index reset).
    """
    root = Path(root)
    if trials is None:
        trials = wise_trials(root, log=log)
    available = set(zip(trials["subject"], trials["exercise"]))
    tables, left_out = {}, []
    for subject in trials["subject"].unique():
        path = root / subject / f"{subject}_true.txt"
        if not path.is_file():
            continue
        table, _ = load_wise_peaks(path)
        usable = []
        for exercise in table["exercise"]:
            usable.append(exercise in WISE_EXERCISES and (subject, exercise) in available)
        for exercise, rows in table[[not u for u in usable]].groupby("exercise", sort=False):
            why = ("not a WISE exercise code" if exercise not in WISE_EXERCISES
                   else "no trial file of this exercise in the subject's folder")
            left_out.append(f"  - {subject}/{path.name}: {exercise} ({len(rows)} rows): {why}")
        tables[subject] = table[usable].reset_index(drop=True)
    if left_out:
        note = f"{root}: WISE peak-table rows left out of the comparison:\n" + "\n".join(left_out)
        logging.getLogger(__name__).warning(note)
        if log is not None:
            log(note)
        warnings.warn(note, DatasetCopyWarning, stacklevel=2)
    return tables


# ---------------------------------------------------------------------------------------------------------------
# Loaders into Recordings and Sessions: BROAD trials, the tyrex smartphone recordings, Xsens MT Manager exports.
# ---------------------------------------------------------------------------------------------------------------
#
# Frames: every orientation limbkit returns is R_GS in NWU. BROAD's optical quaternions refer to ENU and are
# converted here, once, with limbkit.frames (the only place that knows ENU). The tyrex Qualisys rigid body refers to
# the lab frame of the motion capture, which is neither the earth frame nor the phone frame: it is returned as it
# is (reference frame "qualisys"), and the two constant rotations are estimated by limbkit.benchmark.

BROAD_VARIABLES: dict[str, int] = {
    "imu_gyr": 3,
    "imu_acc": 3,
    "imu_mag": 3,
    "opt_quat": 4,
    "opt_pos": 3,
    "movement": 1,
    "sampling_rate": 1,
}
"""Variables every BROAD trial file holds (``.mat`` or ``.hdf5``), with their number of columns."""

_BROAD_GROUPS_OF_NUMBER = (
    (range(1, 24), "undisturbed"),
    (range(24, 28), "acc_disturbed"),
    (range(28, 40), "mag_disturbed"),
)


def broad_group(trial: str) -> str:
    """``undisturbed`` (trials 01-23), ``acc_disturbed`` (24-27: tapping, vibration) or ``mag_disturbed`` (28-39),
    from the number that starts a BROAD trial name (e.g. ``"28_disturbed_stationary_magnet_A"``)."""
    head = Path(str(trial)).name.split("_", 1)[0]
    if not head.isdigit():
        raise ValueError(f"{trial!r} is not a BROAD trial name (NN_<group>_<description>)")
    number = int(head)
    for numbers, group in _BROAD_GROUPS_OF_NUMBER:
        if number in numbers:
            return group
    raise ValueError(f"{trial!r}: BROAD trials are numbered 01-39")


def _read_broad_mat(path: Path) -> dict:
    from scipy.io import loadmat

    try:
        content = loadmat(path)
    except Exception as exc:  # scipy raises ValueError, OSError, zlib.error, ... for a damaged file
        raise ValueError(f"{path}: not a readable MATLAB file, perhaps truncated ({type(exc).__name__}: {exc}); "
                         "fetch it again with `limbkit fetch-data broad`") from None
    return {k: v for k, v in content.items() if not k.startswith("__")}


def _read_broad_hdf5(path: Path) -> dict:
    try:
        import h5py
    except ImportError:
        raise ImportError(f"{path}: reading BROAD .hdf5 files needs the h5py package (pip install h5py); the .mat "
                          "files of the same trials need only scipy") from None
    import numpy as np

    try:
        with h5py.File(path, "r") as handle:
            content = {name: np.asarray(handle[name]) for name in handle.keys() if isinstance(handle[name], h5py.Dataset)}
            for name, value in handle.attrs.items():  # a scalar such as the sampling rate may be an attribute
                content.setdefault(name, np.asarray(value))
    except OSError as exc:
        raise ValueError(f"{path}: not a readable HDF5 file, perhaps truncated ({exc}); fetch it again") from None
    return content


def read_broad_arrays(path: Path | str) -> dict:
    """The variables of one BROAD trial file as float arrays, checked.

    Returns
    -------
    dict
        ``imu_gyr``, ``imu_acc``, ``imu_mag``, ``opt_quat`` (ENU, as stored), ``opt_pos`` (N, k) float arrays,
        ``movement`` (N,) bool, ``sampling_rate`` float (Hz).

    Raises
    ------
    FileNotFoundError
        The file does not exist.
    ValueError
        The file is unreadable or truncated, a variable is missing, has the wrong number of columns or a length
        that differs from ``imu_gyr`` (the message names the file and the variable).
    """
    import numpy as np

    path = Path(path)
    if not path.is_file():
        raise FileNotFoundError(f"BROAD trial file not found: {path}")
    suffix = path.suffix.lower()
    if suffix == ".mat":
        content = _read_broad_mat(path)
    elif suffix in (".hdf5", ".h5"):
        content = _read_broad_hdf5(path)
    else:
        raise ValueError(f"{path}: a BROAD trial is a .mat or .hdf5 file, not {suffix or 'a file without suffix'}")
    missing = [name for name in BROAD_VARIABLES if name not in content]
    if missing:
        raise ValueError(f"{path}: missing variable(s) {', '.join(missing)} (a BROAD trial holds "
                         f"{', '.join(BROAD_VARIABLES)}); the file may be truncated")
    arrays = {}
    n_samples = None
    for name, width in BROAD_VARIABLES.items():
        value = np.asarray(content[name], dtype=float)
        if name == "sampling_rate":
            if value.size != 1 or not np.isfinite(value).all() or value.ravel()[0] <= 0:
                raise ValueError(f"{path}: sampling_rate must be one positive number, got {value.ravel()[:3]}")
            arrays[name] = float(value.ravel()[0])
            continue
        if value.ndim == 1 and width == 1:
            value = value[:, None]
        if value.ndim == 2 and value.shape[1] != width and value.shape[0] == width:
            value = value.T  # HDF5 written from MATLAB's column-major order
        if value.ndim != 2 or value.shape[1] != width:
            raise ValueError(f"{path}: variable {name} must have {width} column(s), got shape {value.shape}")
        if n_samples is None:
            n_samples = len(value)
        elif len(value) != n_samples:
            raise ValueError(f"{path}: variable {name} has {len(value)} samples but imu_gyr has {n_samples}; the "
                             "file may be truncated")
        arrays[name] = np.ascontiguousarray(value)
    if n_samples == 0:
        raise ValueError(f"{path}: the trial holds no samples")
    movement = arrays["movement"][:, 0]
    if not np.isin(movement, (0.0, 1.0)).all():
        raise ValueError(f"{path}: variable movement must hold only 0 and 1")
    arrays["movement"] = movement.astype(bool)
    return arrays


def _segments(mask):
    """Half-open ``(start, stop)`` index ranges where a boolean mask is True."""
    import numpy as np

    padded = np.concatenate([[False], np.asarray(mask, dtype=bool), [False]])
    edges = np.flatnonzero(np.diff(padded.astype(np.int8)))
    return list(zip(edges[::2], edges[1::2]))


def _broad_trial_info(path: Path) -> dict:
    """Description and groups of a trial from the ``trials.json`` beside it (empty if there is none)."""
    import json

    index = path.parent / "trials.json"
    if not index.is_file():
        return {}
    try:
        document = json.loads(index.read_text(encoding="utf-8"))
    except json.JSONDecodeError as exc:
        raise ValueError(f"{index}: line {exc.lineno}: not valid JSON ({exc.msg})") from None
    return document.get("trials", {}).get(path.stem, {})


def load_broad_trial(path: Path | str):
    """One BROAD trial (Laidig et al. 2021) as a :class:`~limbkit.recording.Session`.

    Parameters
    ----------
    path : path
        A trial file, ``NN_<group>_<description>.mat`` (as in ``../shared/data/broad/`` and upstream
        ``data_mat/``) or ``.hdf5`` (upstream ``data_hdf5/``, same variables; needs ``h5py``).

    Returns
    -------
    Session
        Subject ``broad``, task ``trialNN``, two recordings on the same time base ``k / sampling_rate``:

        * ``imu``: ``imu_gyr_*`` (rad/s), ``imu_acc_*`` (m/s^2), ``imu_mag_*`` (uT), sensor frame;
        * ``omc``: the optical reference, ``imu_ori_*`` (R_GS of the IMU frame, **NWU**, converted from BROAD's
          ENU), ``imu_pos_*`` (m, NWU), and ``movement_flag`` (1 where the benchmark scores the sample); lost
          optical samples stay NaN. Its events are the movement phases.

        ``meta["limbkit"]`` of each holds the trial name, description, groups (from ``trials.json`` beside the
        file, when present), limbkit's error group (:func:`broad_group`) and the source file.

    Raises
    ------
    FileNotFoundError, ValueError
        See :func:`read_broad_arrays`.
    """
    import numpy as np
    import pandas as pd

    from limbkit import frames
    from limbkit.recording import Recording, Session

    path = Path(path)
    arrays = read_broad_arrays(path)
    fs_hz = arrays["sampling_rate"]
    n_samples = len(arrays["imu_gyr"])
    time_s = np.arange(n_samples) / fs_hz
    info = _broad_trial_info(path)
    number = path.stem.split("_", 1)[0]
    task = f"trial{number}" if number.isdigit() else "trial"
    meta = {"limbkit": {
        "synthetic": False,
        "dataset": "broad",
        "trial": path.stem,
        "description": info.get("description", ""),
        "groups": list(info.get("groups", [])),
        "error_group": broad_group(path.stem) if number.isdigit() else "",
        "source": path.name,
    }}
    imu = Recording.from_arrays(
        "imu", fs_hz, time_s,
        {("imu", "acc"): arrays["imu_acc"], ("imu", "gyr"): arrays["imu_gyr"], ("imu", "mag"): arrays["imu_mag"]},
        units={"acc": "m/s^2", "gyr": "rad/s", "mag": "uT"}, reference_frame="local", meta=meta, task_name=task,
    )
    movement = arrays["movement"]
    phases = _segments(movement)
    events = pd.DataFrame({
        "onset": pd.Series([start / fs_hz for start, _ in phases], dtype="float64"),
        "duration": pd.Series([(stop - start) / fs_hz for start, stop in phases], dtype="float64"),
        "trial_type": pd.Series(["movement"] * len(phases), dtype="str"),
    })
    omc = Recording.from_arrays(
        "omc", fs_hz, time_s,
        {("imu", "ori"): frames.quat_nwu_from_enu(arrays["opt_quat"]),
         ("imu", "pos"): frames.vec_nwu_from_enu(arrays["opt_pos"]),
         ("movement", "flag"): movement.astype(np.int64)},
        units={"ori": "n/a", "pos": "m", "flag": "n/a"},
        reference_frame={"ori": "global", "pos": "global", "flag": "n/a"},
        meta=meta, events=events, task_name=task,
    )
    return Session(subject="broad", task=task, recordings={"imu": imu, "omc": omc})


def broad_trial_files(root: Path | str) -> list[Path]:
    """The BROAD trial files (``NN_*.mat``, else ``NN_*.hdf5``) in ``root``, in trial order."""
    root = Path(root)
    if not root.is_dir():
        raise FileNotFoundError(f"BROAD folder not found: {root}")
    files = sorted(p for p in root.glob("[0-9][0-9]_*.mat"))
    if not files:
        files = sorted(p for p in root.glob("[0-9][0-9]_*.hdf5"))
    return files


# --- tyrex: smartphone benchmark (Android text files + Qualisys .mat) -------------------------------------------

TYREX_PHONE_STREAMS = ("acc", "gyr", "mag", "ori")
"""Streams of a tyrex recording that become channels of the ``phone`` recording (``ori``: Android's rotation vector)."""

TYREX_RECORDING_FILES = ("accelerometer.txt", "gyroscope-calibrated.txt", "magnetometer-calibrated.txt",
                         "rotation-vector.txt", "timeAlignment.txt")
"""Files of an ``android/<recording>/`` folder that :func:`load_tyrex_recording` needs (beside the Qualisys export
``qualisys/<recording>.mat``). The calibration sessions of the dataset (``calib_*``) have no ``timeAlignment.txt``:
they were not recorded beside the motion capture."""

TYREX_IOS_RECORDING_FILES = ("accelerometer.txt", "gyroscope.txt", "magnetometer-calibrated.txt", "attitude.txt",
                             "description.txt", "timeAlignment.txt")
"""Files of an ``ios/<recording>/`` folder that :func:`load_tyrex_recording` needs (beside the Qualisys export)."""

STANDARD_GRAVITY_M_S2 = 9.80665
"""The conversion of Core Motion's accelerations (in g) to m/s^2."""

# The iOS files (iPhone 4S, Core Motion), each line "time value...", space-separated, time in s on the phone's
# clock since boot; description.txt gives BootTime, the clock reading at the start of the recording (the time
# origin of timeAlignment.txt, as the Android files' times start at 0). Checked on the two shared recordings:
#   accelerometer.txt  x y z in g, Core Motion's sign (a phone at rest face up reads z = -1 g): the specific force
#                      is MINUS the value; |a| at rest 1.009-1.013 g; about 90 Hz;
#   gyroscope.txt      x y z rad/s (device motion's rotation rate, bias-compensated), 107.5 Hz;
#   magnetometer-calibrated.txt  x y z uT and Core Motion's calibration accuracy (-1 uncalibrated, 0 low,
#                      1 medium, 2 high), 107.5 Hz; |B| 40-42 uT (magnetometer.txt is the raw field, offsets
#                      of about 600 uT, 38 Hz, not used);
#   attitude.txt       w x y z, the rotation taking device-frame vectors into Core Motion's reference frame, which
#                      is x magnetic north, z up (i.e. NWU): the specific force rotated by it averages +z (0.99-1.005
#                      g) and the calibrated field averages (0.47..0.54, 0.00, -0.84) -- north and down, no west
#                      part, dip 57-61 deg; read as x y z w, or inverted, neither holds.
# The device axes are Android's: x right, y up the screen, z out of the screen.


def _read_tyrex_columns(path: Path, n_values: int, *, min_values: int | None = None):
    """(time, values) of a tyrex text file with ``n_values`` numbers after the time (``min_values`` to accept
    fewer); ValueError names the file and the first bad line."""
    import numpy as np

    if not path.is_file():
        raise FileNotFoundError(f"tyrex sensor file not found: {path}")
    rows, width = [], None
    for number, line in enumerate(_read_lines(path), start=1):
        fields = line.split()
        if not fields:
            continue
        if width is None:
            width = len(fields)
            low = 1 + (min_values if min_values is not None else n_values)
            if not low <= width <= 1 + n_values:
                raise ValueError(f"{path}, line {number}: {width} fields, expected the time and {n_values} values")
        if len(fields) != width:
            raise ValueError(f"{path}, line {number}: {len(fields)} fields, earlier lines have {width}")
        try:
            rows.append([float(v) for v in fields])
        except ValueError:
            bad = next(v for v in fields if not _is_number(v))
            raise ValueError(f"{path}, line {number}: {bad!r} is not a number") from None
    if len(rows) < 2:
        raise ValueError(f"{path}: {len(rows)} samples, a recording needs at least 2")
    table = np.asarray(rows, dtype=float)
    if np.any(np.diff(table[:, 0]) <= 0):
        first = int(np.flatnonzero(np.diff(table[:, 0]) <= 0)[0])
        raise ValueError(f"{path}: time does not increase at sample {first + 2} ({table[first, 0]:g} s -> "
                         f"{table[first + 1, 0]:g} s)")
    return table[:, 0], table[:, 1:]


def _read_tyrex_ios(folder: Path) -> dict:
    """The streams of an ``ios/<recording>/`` folder in limbkit's units and frames (see the notes above)."""
    import configparser

    import numpy as np

    description = folder / "description.txt"
    parser = configparser.ConfigParser(interpolation=None)
    try:
        parser.read_string(_read_lines(description) and "\n".join(_read_lines(description)), source=str(description))
        boot_s = float(parser["Time"]["BootTime"])
    except (configparser.Error, KeyError, ValueError) as exc:
        raise ValueError(f"{description}: expected a [Time] section with BootTime = <seconds> ({exc})") from None
    alignment = folder / "timeAlignment.txt"
    fields = "\n".join(_read_lines(alignment)).split()
    if len(fields) != 1 or not _is_number(fields[0]):
        raise ValueError(f"{alignment}: expected one number (the phone-to-Qualisys offset in s), got {fields[:3]}")
    streams = {}
    t, values = _read_tyrex_columns(folder / "accelerometer.txt", 3)
    streams["acc"] = (t - boot_s, -STANDARD_GRAVITY_M_S2 * values)
    t, values = _read_tyrex_columns(folder / "gyroscope.txt", 3)
    streams["gyr"] = (t - boot_s, values)
    t, values = _read_tyrex_columns(folder / "magnetometer-calibrated.txt", 4, min_values=3)
    streams["mag"] = (t - boot_s, values[:, :3])
    accuracy = values[:, 3] if values.shape[1] == 4 else np.full(len(t), np.nan)
    t, values = _read_tyrex_columns(folder / "attitude.txt", 4)
    norms = np.linalg.norm(values, axis=1)
    if np.any(np.abs(norms - 1.0) > 1e-2):
        bad = int(np.flatnonzero(np.abs(norms - 1.0) > 1e-2)[0])
        raise ValueError(f"{folder / 'attitude.txt'}, sample {bad + 1}: |q| = {norms[bad]:.4f}, not a unit quaternion")
    streams["ori"] = (t - boot_s, values / norms[:, None])
    levels, counts = np.unique(accuracy[np.isfinite(accuracy)], return_counts=True)
    return {"streams": streams, "boot_time_s": boot_s, "time_alignment_s": float(fields[0]),
            "mag_accuracy_counts": {str(int(level)): int(n) for level, n in zip(levels, counts)}}


def _interpolate_stream(target_s, time_s, values, *, max_gap_s: float, quaternion: bool = False):
    """``values`` (at ``time_s``) linearly interpolated at ``target_s``; NaN outside the stream and inside gaps
    longer than ``max_gap_s``. Quaternions are made sign-continuous first and renormalised after."""
    import numpy as np

    from limbkit import frames

    values = np.asarray(values, dtype=float)
    if quaternion:
        values = frames.quat_continuous(values)
    out = np.column_stack([np.interp(target_s, time_s, values[:, i]) for i in range(values.shape[1])])
    index = np.searchsorted(time_s, target_s)
    inside = (index > 0) & (index < len(time_s))
    before = time_s[np.clip(index - 1, 0, len(time_s) - 1)]
    after = time_s[np.clip(index, 0, len(time_s) - 1)]
    exact = np.isin(target_s, time_s)
    usable = exact | (inside & (after - before <= max_gap_s))
    out[~usable] = np.nan
    if quaternion:
        with np.errstate(invalid="ignore"):
            out /= np.linalg.norm(out, axis=1, keepdims=True)
    return out


def _read_qualisys_mat(path: Path):
    """Frame rate, rigid-body rotation matrices ``(N, 3, 3)`` (body to Qualisys frame), positions (N, 3) in mm,
    body name and the file's own time stamp, from a Qualisys Track Manager MATLAB export."""
    import numpy as np
    from scipy.io import loadmat

    if not path.is_file():
        raise FileNotFoundError(f"Qualisys export not found: {path}")
    try:
        content = loadmat(path, squeeze_me=True, struct_as_record=False)
    except Exception as exc:
        raise ValueError(f"{path}: not a readable MATLAB file, perhaps truncated ({type(exc).__name__}: {exc})") from None
    structs = [v for k, v in content.items() if not k.startswith("__") and hasattr(v, "_fieldnames")]
    if len(structs) != 1:
        raise ValueError(f"{path}: expected one Qualisys export structure, found {len(structs)}")
    export = structs[0]
    for field in ("FrameRate", "Frames", "RigidBodies"):
        if field not in export._fieldnames:
            raise ValueError(f"{path}: the export has no field {field!r} (fields: {export._fieldnames})")
    bodies = export.RigidBodies
    for field in ("Rotations", "Positions"):
        if field not in bodies._fieldnames:
            raise ValueError(f"{path}: RigidBodies has no field {field!r}")
    rotations = np.asarray(bodies.Rotations, dtype=float)
    positions = np.asarray(bodies.Positions, dtype=float)
    n_frames = int(export.Frames)
    if rotations.shape != (9, n_frames) or positions.shape != (3, n_frames):
        raise ValueError(f"{path}: one rigid body of {n_frames} frames expected (Rotations 9 x N, Positions 3 x N), "
                         f"got {rotations.shape} and {positions.shape}")
    # The 9 values of a frame are the matrix in MATLAB's column-major order (checked on the data: the body rates
    # of that reading match the phone's gyroscope, the row-major reading does not).
    matrices = rotations.T.reshape(n_frames, 3, 3).transpose(0, 2, 1)
    return float(export.FrameRate), matrices, positions.T, str(getattr(bodies, "Name", "")), str(export.Timestamp)


def load_tyrex_recording(folder: Path | str, qualisys: Path | str | None = None):
    """One recording of the tyrex smartphone benchmark (Michel et al. 2017) as a :class:`~limbkit.recording.Session`.

    Parameters
    ----------
    folder : path
        ``<dataset>/android/<recording>/`` (the Android text files, read by
        :func:`limbkit.devices.phone.read_tyrex_android`) or ``<dataset>/ios/<recording>/`` (the iOS Core Motion
        files, recognised by their ``attitude.txt``; see the notes above :func:`_read_tyrex_ios`).
    qualisys : path, optional
        The Qualisys export; default ``<dataset>/qualisys/<recording>.mat``.

    Returns
    -------
    Session
        Subject ``tyrex``, task = the recording name without underscores; two recordings on the phone's clock
        (s from the start of the phone recording):

        * ``phone``, on the accelerometer's time stamps (about 200 Hz; ``SamplingFrequency`` their median rate):
          ``phone_acc_*`` (m/s^2), ``phone_gyr_*`` (rad/s, Android's calibrated gyroscope), ``phone_mag_*`` (uT,
          calibrated), ``phone_ori_*`` (Android's rotation vector as R_GS in **NWU**), the last three linearly
          interpolated onto those time stamps (quaternions sign-continuous, renormalised) and NaN inside gaps of
          their own stream longer than 3 of its median intervals (the undisturbed recording's gyroscope has one of
          24 s);
        * for an iOS recording the same channels, on the **gyroscope's** time stamps (107.5 Hz, the device-motion
          stream; the accelerometer's 90 Hz are interpolated): ``phone_acc_*`` the specific force in m/s^2 (Core
          Motion's g, sign reversed, times 9.80665), ``phone_gyr_*`` (rad/s), ``phone_mag_*`` (uT, Core Motion's
          calibrated field), ``phone_ori_*`` (Core Motion's attitude, already R_GS in **NWU**: x magnetic north,
          z up); times are the phone clock minus ``BootTime`` of ``description.txt``;
        * ``qualisys`` (60 Hz): ``rigidbody_ori_*`` (the body's rotation to the **Qualisys lab frame**, not the
          earth frame) and ``rigidbody_pos_*`` (m), its time stamps moved onto the phone's clock with the
          recording's ``timeAlignment.txt``: ``t_phone = t_qualisys - offset`` (the sign checked on the data: the
          angular rates of the two systems then coincide).

    Raises
    ------
    FileNotFoundError
        The folder, a needed sensor file or the Qualisys export is missing (named).
    ValueError
        A file is unreadable or truncated (named, with the line for text files).
    """
    import numpy as np

    from limbkit.devices import phone as phone_files

    folder = Path(folder)
    if not folder.is_dir():
        raise FileNotFoundError(f"tyrex recording folder not found: {folder}")
    name = folder.name
    ios = (folder / "attitude.txt").is_file()
    needed = TYREX_IOS_RECORDING_FILES if ios else TYREX_RECORDING_FILES
    absent = [f for f in needed if not (folder / f).is_file()]
    if absent:
        raise FileNotFoundError(f"{folder}: missing {', '.join(absent)}")
    qualisys = Path(qualisys) if qualisys is not None else folder.parent.parent / "qualisys" / f"{name}.mat"
    if ios:
        return _tyrex_session(folder, qualisys, _read_tyrex_ios(folder), platform="ios")
    try:
        export = phone_files.read_tyrex_android(folder)
    except phone_files.DecodeError as exc:
        raise ValueError(str(exc)) from None
    streams = {kind: (np.asarray(export[kind].time_s, dtype=float), np.asarray(export[kind].values, dtype=float))
               for kind in ("acc", "gyr", "mag", "ori")}
    properties = export.meta.get("properties", {})
    return _tyrex_session(folder, qualisys, {"streams": streams, "time_alignment_s": float(export.meta["time_alignment_s"]),
                                             "device": properties.get("Device", {}), "ori_enu": True},
                          platform="android")


def _tyrex_session(folder: Path, qualisys: Path, content: dict, *, platform: str):
    """The Session of one tyrex recording from its phone streams (limbkit units, ``ori`` R_GS in NWU) and its
    Qualisys export."""
    import numpy as np

    from limbkit import frames
    from limbkit.recording import Recording, Session

    name = folder.name
    streams = content["streams"]
    offset_s = float(content["time_alignment_s"])
    base_kind = "acc" if platform == "android" else "gyr"
    time_s = streams[base_kind][0]
    if len(time_s) < 2 or np.any(np.diff(time_s) <= 0):
        raise ValueError(f"{folder}: the {base_kind} time stamps must increase")
    arrays = {("phone", base_kind): np.asarray(streams[base_kind][1], dtype=float)}
    gaps = {}
    for kind in ("acc", "gyr", "mag", "ori"):
        if kind == base_kind:
            continue
        t, values = streams[kind]
        step = float(np.median(np.diff(t)))
        arrays[("phone", kind)] = _interpolate_stream(time_s, t, values, max_gap_s=3.0 * step,
                                                      quaternion=kind == "ori")
        long_gaps = np.flatnonzero(np.diff(t) > 3.0 * step)
        gaps[kind] = [[float(t[i]), float(t[i + 1])] for i in long_gaps]
    if content.get("ori_enu"):  # Android's rotation vector refers to ENU: converted after the interpolation
        arrays[("phone", "ori")] = frames.quat_nwu_from_enu(arrays[("phone", "ori")])
    arrays = {key: arrays[key] for key in (("phone", k) for k in ("acc", "gyr", "mag", "ori"))}
    fs_phone = float(1.0 / np.median(np.diff(time_s)))
    task = "".join(ch for ch in name if ch.isalnum()) or "recording"
    others = ", ".join(k for k in ("acc", "gyr", "mag", "ori") if k != base_kind)
    meta_phone = {"limbkit": {
        "synthetic": False, "dataset": "tyrex", "recording": name, "platform": platform,
        "device": content.get("device", {}) if platform == "android" else {"Model": name.split("_")[1]},
        "time_alignment_s": offset_s, "stream_gaps_s": gaps,
        "resampled": f"{others} linearly interpolated onto the "
                     f"{'accelerometer' if base_kind == 'acc' else 'gyroscope'} time stamps",
        "own_fusion": "Android rotation vector" if platform == "android" else "Core Motion attitude (x magnetic north, z up)",
        "source": str(folder.name),
    }}
    if platform == "ios":
        meta_phone["limbkit"].update({
            "boot_time_s": content["boot_time_s"], "mag_accuracy_counts": content["mag_accuracy_counts"],
            "units_converted": "acc: Core Motion g with the sign reversed (specific force) times 9.80665 m/s^2"})
    phone = Recording.from_arrays("phone", fs_phone, time_s, arrays,
                                  units={"acc": "m/s^2", "gyr": "rad/s", "mag": "uT", "ori": "n/a"},
                                  reference_frame={"acc": "local", "gyr": "local", "mag": "local", "ori": "global"},
                                  meta=meta_phone, task_name=task)
    rate_hz, matrices, positions_mm, body, stamp = _read_qualisys_mat(qualisys)
    valid = np.isfinite(matrices).all(axis=(1, 2))
    q_body = np.full((len(matrices), 4), np.nan)
    if valid.any():
        q_body[valid] = frames.quat_continuous(frames.quat_from_matrix(matrices[valid]))
    t_qualisys = np.arange(len(matrices)) / rate_hz - offset_s
    meta_q = {"limbkit": {
        "synthetic": False, "dataset": "tyrex", "recording": name, "rigid_body": body, "qualisys_timestamp": stamp,
        "time_alignment_s": offset_s, "source": qualisys.name,
    }}
    qualisys_recording = Recording.from_arrays(
        "qualisys", rate_hz, t_qualisys,
        {("rigidbody", "ori"): q_body, ("rigidbody", "pos"): positions_mm / 1000.0},
        units={"ori": "n/a", "pos": "m"}, reference_frame="qualisys", meta=meta_q, task_name=task)
    qualisys_recording.channels_sidecar = {"reference_frame": {"Levels": {"qualisys": {
        "Description": "The Qualisys lab frame of the motion capture (z up as calibrated, heading arbitrary): "
                       "neither the earth frame nor the phone frame"}}}}
    return Session(subject="tyrex", task=task, recordings={"phone": phone, "qualisys": qualisys_recording})


@dataclass(frozen=True)
class TyrexSurvey:
    """What a tyrex dataset copy holds, as :func:`tyrex_survey` found it.

    Attributes
    ----------
    recordings : tuple of Path
        The ``android/<recording>/`` and ``ios/<recording>/`` folders :func:`load_tyrex_recording` can load (every
        file of :data:`TYREX_RECORDING_FILES`, resp. :data:`TYREX_IOS_RECORDING_FILES`, and the Qualisys export
        present): the Android ones sorted, then the iOS ones sorted.
    skipped : tuple of (str, str)
        Every other recording folder, as ``("<platform>/<folder>", reason)``: the calibration sessions (no
        motion capture), recordings without a needed file or their Qualisys export.
    """

    recordings: tuple[Path, ...]
    skipped: tuple[tuple[str, str], ...]

    def note(self) -> str:
        """One line per skipped folder with the reason; empty when nothing was skipped."""
        if not self.skipped:
            return ""
        lines = [f"tyrex: {len(self.skipped)} folder(s) skipped (not loadable as benchmark recordings):"]
        lines += [f"  - {folder}: {reason}" for folder, reason in self.skipped]
        return "\n".join(lines)


TYREX_REGISTERED_RECORDINGS: tuple[str, ...] = ("Guillaume_Nexus5_Dist_AR", "Guillaume_Nexus5_NoDist_AR")
"""The recordings the stored smartphone benchmark results cover (notebook 10's default): the first two the
registry listed. The registry (``DATASETS["tyrex"]``, what :func:`fetch` downloads) now holds more (Android and
iOS recordings, calibration sessions); scoring them is asked for by name (``TYREX_RECORDINGS``)."""


def _tyrex_problem(folder: Path, needed: tuple[str, ...]) -> str | None:
    """Why :func:`load_tyrex_recording` cannot load ``folder`` (with its default Qualisys export), or None."""
    problems = []
    if folder.name.startswith("calib_"):
        problems.append("a sensor calibration session, not a benchmark recording")
    absent = [f for f in needed if not (folder / f).is_file()]
    if absent:
        problems.append(f"no {', '.join(absent)}")
    qualisys = folder.parent.parent / "qualisys" / f"{folder.name}.mat"
    if not qualisys.is_file():
        problems.append(f"no Qualisys export qualisys/{qualisys.name}")
    return "; ".join(problems) or None


def tyrex_survey(root: Path | str) -> TyrexSurvey:
    """The loadable recordings of a tyrex dataset copy, and every other recording folder with why it was skipped.

    Loadable: an ``android/<recording>/`` folder holding every file of :data:`TYREX_RECORDING_FILES`, or an
    ``ios/<recording>/`` folder holding every file of :data:`TYREX_IOS_RECORDING_FILES`, whose Qualisys export
    ``qualisys/<recording>.mat`` exists, and that is not a calibration session (``calib_*``: recorded without
    the motion capture, no time alignment, nothing to score against). Skipped, with the reason: the calibration
    sessions and the folders missing a needed file or their export. Only existence is checked: a present but
    broken file is reported when it is loaded.

    Raises
    ------
    FileNotFoundError
        ``root`` has neither an ``android/`` nor an ``ios/`` sub-folder.
    """
    root = Path(root)
    android, ios = root / "android", root / "ios"
    if not android.is_dir() and not ios.is_dir():
        raise FileNotFoundError(f"tyrex folder has no android/ sub-folder (nor ios/): {root}")
    recordings, skipped = [], []
    for platform, needed in (("android", TYREX_RECORDING_FILES), ("ios", TYREX_IOS_RECORDING_FILES)):
        base = root / platform
        if not base.is_dir():
            continue
        for folder in sorted(p for p in base.iterdir() if p.is_dir()):
            problem = _tyrex_problem(folder, needed)
            if problem is None:
                recordings.append(folder)
            else:
                skipped.append((f"{platform}/{folder.name}", problem))
    return TyrexSurvey(recordings=tuple(recordings), skipped=tuple(skipped))


def tyrex_recordings(root: Path | str, *, log: Callable[[str], None] | None = None) -> list[Path]:
    """The recording folders of a tyrex dataset copy that :func:`load_tyrex_recording` can load, sorted.

    The other folders (calibration sessions, recordings without a needed file or export) are left out;
    what was left out and why is logged (logger ``limbkit.datasets``, level INFO) and passed to ``log`` when given.
    :func:`tyrex_survey` returns both lists.
    """
    survey = tyrex_survey(root)
    if survey.skipped:
        note = survey.note()
        logging.getLogger(__name__).info(note)
        if log is not None:
            log(note)
    return list(survey.recordings)


# --- Xsens MT Manager text exports ------------------------------------------------------------------------------


def load_mtmanager(path: Path | str, *, fs_hz: float | None = None):
    """An Xsens MT Manager text export as a :class:`~limbkit.recording.Recording` (tracksys ``xsens``).

    Channels ``imu_acc_*`` (m/s^2), ``imu_gyr_*`` (rad/s), ``imu_mag_*`` (normalised to the earth field: units
    ``n/a``, raw unit ``a.u.``) and ``imu_ori_*`` (the Xsens on-board orientation, sensor to the Xsens global frame:
    x magnetic north, z up, i.e. NWU) -- those the file has -- on the time base of the unwrapped sample counter
    divided by the sample rate (read from the header unless ``fs_hz`` is given).

    Raises
    ------
    FileNotFoundError
        The file does not exist.
    ValueError
        The file is not an MT Manager export or a line is malformed (the message names the line).
    """
    import numpy as np

    from limbkit.devices import xsens
    from limbkit.devices.errors import DecodeError
    from limbkit.recording import Recording

    path = Path(path)
    if not path.is_file():
        raise FileNotFoundError(f"MT Manager export not found: {path}")
    try:
        export = xsens.read_mtmanager_txt(path, fs_hz=fs_hz)
    except DecodeError as exc:
        raise ValueError(str(exc)) from None
    arrays, units, raw_units, frames_of = {}, {}, {}, {}
    for kind, unit in (("acc", "m/s^2"), ("gyr", "rad/s"), ("mag", "n/a"), ("ori", "n/a")):
        if kind in export:
            arrays[("imu", kind)] = np.asarray(export[kind].values, dtype=float)
            units[kind] = unit
            raw_units[kind] = "a.u." if kind == "mag" else "n/a"
            frames_of[kind] = "global" if kind == "ori" else "local"
    if not arrays:
        raise ValueError(f"{path}: no acc/gyr/mag/ori columns")
    time_s = np.asarray(next(iter(export.streams.values())).time_s, dtype=float)
    meta = {"limbkit": {"synthetic": False, "dataset": "xsens-mtmanager", "source": path.name,
                        "header": export.meta.get("header", {})}}
    return Recording.from_arrays("xsens", export.meta["fs_hz"], time_s, arrays, units=units, raw_units=raw_units,
                                 reference_frame=frames_of, meta=meta)
