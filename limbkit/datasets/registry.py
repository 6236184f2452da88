"""The registry: every dataset limbkit is checked against, by name (:data:`DATASETS`, :func:`dataset_info`)."""

from __future__ import annotations

from collections.abc import Iterable

from limbkit.datasets.file_tables import (
    BROAD_FILES,
    IMUCAL_FILES,
    TYREX_FILES,
    WISE_FILES,
    XSENS_MTMANAGER_FILES,
    XSENS_XBUS_FILES,
)
from limbkit.datasets.model import DatasetFile, DatasetInfo


def _files(rows: Iterable[tuple[str, int, str]], rules: dict[str, str]) -> tuple[DatasetFile, ...]:
    """Registry rows -> DatasetFiles. ``rules`` maps a local path or folder prefix (ending in ``/``, or ``""``
    for everything else) to its upstream path or prefix; an exact path beats a prefix, the longest prefix wins.
    """
    files = []
    for path, size_bytes, sha256 in rows:
        if path in rules:
            upstream = rules[path]
        else:
            prefixes = [p for p in rules if p.endswith("/") or p == ""]
            best = max((p for p in prefixes if path.startswith(p)), key=len, default=None)
            if best is None:
                raise ValueError(f"no upstream rule for {path!r}")
            upstream = rules[best] + path[len(best) :]
        files.append(DatasetFile(path, size_bytes, sha256, upstream))
    return tuple(files)


DATASETS: dict[str, DatasetInfo] = {
    "broad": DatasetInfo(
        name="broad",
        repository="dlaidig/broad",
        commit="7e2f8189bb4a3ac91eae32c69b6bc87f08a6e2ad",
        upstream_folder="data_mat",
        licence="CC-BY-4.0",
        citation=(
            'Laidig D., Caruso M., Cereatti A., Seel T., "BROAD - A Benchmark for Robust Inertial Orientation '
            'Estimation", Data 6(7):72, 2021, doi:10.3390/data6070072'
        ),
        description=(
            "BROAD benchmark, 20 of its 39 trials (MATLAB .mat): IMU gyr/acc/mag at 285.714 Hz beside optical "
            "ground-truth orientation; validates orientation filters"
        ),
        files=_files(BROAD_FILES, {"": "data_mat/", "LICENSE": "LICENSE"}),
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
            'Küderle A., Roth N., Richer R., Eskofier B., "imucal - A Python library to calibrate 6 DOF IMUs", '
            "doi:10.5281/zenodo.5639238 (example data of the imucal repository)"
        ),
        description=(
            "a real uncalibrated low-cost IMU (NilsPod) Ferraris session: six static faces and a 360 deg turn "
            "about each axis; validates six-position accelerometer and gyroscope calibration"
        ),
        files=_files(IMUCAL_FILES, {"": "example_data/", "LICENSE": "LICENSE"}),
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
            'Michel T., Genevès P., Fourati H., Layaïda N., "On Attitude Estimation with Smartphones", '
            "IEEE International Conference on Pervasive Computing and Communications (PerCom), 2017"
        ),
        description=(
            "10 of 126 recordings (8 Nexus 5 on Android, 2 iPhone 4S on iOS; held in front, phoning, in a pocket, "
            "swinging; with and without magnetic disturbance) and 3 Nexus 5 calibration sessions: raw phone sensors "
            "beside a Qualisys rigid body; validates smartphone import and filters"
        ),
        files=_files(TYREX_FILES, {"": "datasets/", "LICENCE": "LICENCE", "UPSTREAM_README.md": "README.md"}),
        layout=("android/*/accelerometer.txt", "ios/*/accelerometer.txt", "qualisys/*.mat"),
        layout_description=(
            "android/<recording>/ and ios/<recording>/ folders of sensor text files "
            "(accelerometer.txt, ...), qualisys/<recording>.mat"
        ),
    ),
    "wise": DatasetInfo(
        name="wise",
        repository="rashwinr/WISE",
        commit="535a8ad",
        upstream_folder="matlab/kinect+imudata",
        licence="Apache-2.0",
        citation=(
            'Rajkumar A., Vulpi F., Bethi S. R., Wazir H. K., Raghavan P., Kapila V., "Wearable Inertial '
            'Sensors for Range of Motion Assessment", IEEE Sensors Journal 20(7), 2020; data of the WISE '
            "repository (rashwinr/WISE)"
        ),
        description=(
            "10 subjects, 10 shoulder/elbow exercises each: IMU-jacket (BNO055) joint angles beside Kinect v2 "
            "angles, with per-repetition peak tables; validates range of motion and test-retest"
        ),
        files=_files(WISE_FILES, {"": "matlab/kinect+imudata/", "LICENSE": "LICENSE"}),
        layout=("*/*_WISE+KINECT_*.txt", "*/*_true.txt"),
        layout_description=(
            "one folder per subject, <subject>/<subject>_WISE+KINECT_testing_<date time>_"
            "<exercise>.txt (and <subject>_true.txt peak tables)"
        ),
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
        files=_files(XSENS_MTMANAGER_FILES, {"": "tests/data/", "LICENSE": "LICENSE.txt"}),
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
        files=_files(XSENS_XBUS_FILES, {"": "testdata/", "LICENSE": "LICENSE"}),
        layout=("*/output.bin",),
        layout_description="capture folders <n>/output.bin (with <n>/messages.golden)",
    ),
}
"""limbkit's name -> :class:`DatasetInfo`."""


def dataset_info(name: str) -> DatasetInfo:
    """The registry entry for ``name``; an unknown name raises ``KeyError`` listing the known ones."""
    try:
        return DATASETS[name]
    except KeyError:
        raise KeyError(f"unknown dataset {name!r}; known: {', '.join(DATASETS)}") from None
