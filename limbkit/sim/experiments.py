"""The simulated experiments of the paper: every protocol (bench and arm) in writing order, and the BIDS dataset.

The bench protocols (calibration, turntable, goniometer: :mod:`limbkit.sim.bench`) come first, then the arm tasks
(E5-E9, :mod:`limbkit.sim.arm`); their random streams are keyed by their own task names, so appending one changes
nothing drawn for another. :func:`simulate_session` turns a protocol into a Session, :func:`simulate_dataset`
writes them all. A device's exact truth is :func:`device_truth` (:mod:`limbkit.sim.truth`).
"""

from __future__ import annotations

from pathlib import Path

from tqdm import tqdm

from limbkit.recording import write_dataset_description, write_participants, write_readme, write_session
from limbkit.sim import sensors
from limbkit.sim.arm import arm_protocols
from limbkit.sim.bench import (  # noqa: F401  (re-exported: the bench protocols' names, where callers look them up)
    REST_S,
    SIXPOS_POSES,
    TURNTABLE_RADIUS_M,
    TURNTABLE_REVOLUTIONS,
    BenchProtocol,
    Mount,
    bench_protocols,
    goniometer_plan,
    magcal_plan,
    simulate_device_recording,
    simulate_truth_recording,
    sixpos_plan,
)
from limbkit.sim.protocol import (  # noqa: F401  (re-exported)
    ACQ_DATE,
    GENERATOR,
    SIM_MODEL_VERSION,
    SUBJECT,
    TEMPERATURE_C,
    Protocol,
)
from limbkit.sim.site import DEFAULT_SITE, Site, SiteField, site_field
from limbkit.sim.truth import device_truth  # noqa: F401  (re-exported: the sidecars name it here)


def protocols() -> tuple[Protocol, ...]:
    """Every protocol of the simulated dataset, in writing order: the bench's, then the arm tasks."""
    return bench_protocols() + arm_protocols()


def protocol(task: str, run: int | None = None) -> Protocol:
    """The protocol of ``task`` (and ``run``); KeyError listing the known ones otherwise."""
    for p in protocols():
        if p.task == task and p.run == run:
            return p
    known = sorted({(p.task, p.run) for p in protocols()}, key=lambda k: (k[0], k[1] or 0))
    raise KeyError(f"no protocol task={task!r} run={run!r}; known: {known}")


def simulate_session(
    protocol: Protocol,
    seed: int = 0,
    site: Site = DEFAULT_SITE,
    options: sensors.SimulationOptions | None = None,
    field: SiteField | None = None,
):
    """Simulate one protocol: a Session with one Recording per mounted device plus ``truth``.

    ``field`` (the site's :class:`~limbkit.sim.site.SiteField`) may be passed to skip its computation.
    """
    return protocol.simulate_session(seed, field=field, options=options, site=site)


# ----------------------------------------------------------------------------------------------------------------
# The dataset
# ----------------------------------------------------------------------------------------------------------------

DATASET_NAME = "limbkit simulated bench experiments (synthetic data, digital twin of Bai et al. 2020)"


def _readme(seed: int) -> str:
    lines = [
        "# limbkit simulated bench experiments",
        "",
        "Synthetic data. Every recording in this dataset was produced by the limbkit simulator (limbkit.sim, model "
        f"version {SIM_MODEL_VERSION}, seed {seed}); none was recorded from a device. It is a digital twin of the "
        "bench experiments of Bai et al., IEEE Access 8 (2020), 54254-54268: the same devices, protocols and "
        "rates, with sensor errors drawn from datasheet and measured parameters (limbkit.sim.sensors, "
        "error_model_table()).",
        "",
        "Subject `bench` is the test rig, not a person. Each session has one recording per device "
        "(tracksys mtx1-4, psmove1-2, wiimote1-2, phone1) and a `truth` recording: the rig's exact "
        "orientation, angular rate and acceleration, specific force and the Earth's field; the truth sidecar "
        "gives each device's mounting rotation and lever arm. Each device sidecar holds the unit's true error "
        "parameters under limbkit.true_parameters.",
        "",
        "The arm tasks (abductionHealthy, abductionPatient, elbowExtension, ninePeg, beanBag) are performed by a "
        "simulated two-segment arm (limbkit.sim.arm), still under subject `bench`: no person was recorded. Their "
        "truth holds the segment orientations and rates, the elbow and wrist positions in the trunk frame and the "
        "true orientation of every device with soft-tissue wobble; each system's clock (the MTx pair, the PS Move "
        "pair, the phone) starts at its own offset (limbkit.true_parameters.clock), and device recordings carry "
        "no task events (those are on the truth's clock).",
        "",
        "Tasks:",
    ]
    seen = set()
    for p in protocols():
        if p.task in seen:
            continue
        seen.add(p.task)
        runs = sum(1 for q in protocols() if q.task == p.task)
        lines.append(f"- `{p.task}` ({p.experiment}{f', {runs} runs' if runs > 1 else ''}): {p.description}")
    lines += [
        "",
        "Frames: global NWU (x magnetic north, y west, z up); orientations are R_GS quaternions, scalar first. "
        f"Site: {DEFAULT_SITE.name}, {DEFAULT_SITE.date.isoformat()} (IGRF field). Regenerate with "
        "`limbkit simulate`.",
    ]
    return "\n".join(lines) + "\n"


def simulate_dataset(out_dir: Path, seed: int = 0, progress: bool = True) -> list[Path]:
    """Write the whole simulated BIDS-motion dataset into ``out_dir``.

    The output is deterministic: the same seed gives byte-identical files.

    Parameters
    ----------
    out_dir : Path
        Dataset root (created if needed).
    seed : int
        Root seed of every random stream.
    progress : bool
        Show a tqdm progress bar (on stderr).

    Returns
    -------
    list of Path
        Every file written.
    """
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    written = [
        write_dataset_description(
            out_dir,
            DATASET_NAME,
            generated_by=[
                {
                    "Name": GENERATOR,
                    "Version": SIM_MODEL_VERSION,
                    "Description": f"limbkit.sim digital twin, model version {SIM_MODEL_VERSION}, seed {seed}",
                }
            ],
        ),
        write_readme(out_dir, _readme(seed)),
        write_participants(
            out_dir,
            [{"participant_id": SUBJECT, "description": "bench test rig (no person)"}],
            descriptions={"description": {"Description": "What the subject is."}},
        ),
    ]
    field = site_field(DEFAULT_SITE)
    for p in tqdm(protocols(), desc="simulating", unit="session", disable=not progress):
        written.extend(write_session(simulate_session(p, seed, field=field), out_dir))
    return written
