"""limbkit.sim: the digital twin of the paper's bench experiments (every output is labelled synthetic).

Submodules (imported on demand, so ``import limbkit.sim`` stays cheap):

* :mod:`limbkit.sim.motion`: exact ground-truth trajectories (static poses, minimum-jerk moves, turntable runs).
* :mod:`limbkit.sim.site`: the Earth's magnetic field and rotation at the calibration site (IGRF).
* :mod:`limbkit.sim.error_model`: the sourced error-model table of the devices.
* :mod:`limbkit.sim.sensors`: random streams, per-unit draws and the raw outputs of each device.
* :mod:`limbkit.sim.mtx_filter`: the MTx's on-board orientation filter (a model of XKF-3);
  :mod:`limbkit.sim.mtx_onboard`: its checks against the datasheet.
* :mod:`limbkit.sim.protocol`: the :class:`~limbkit.sim.protocol.Protocol` base every session shares.
* :mod:`limbkit.sim.truth`: what a device's sensor frame experiences (:func:`~limbkit.sim.truth.device_truth`).
* :mod:`limbkit.sim.bench`: the bench protocols; :mod:`limbkit.sim.arm`: the arm tasks.
* :mod:`limbkit.sim.experiments`: every protocol in writing order, as Sessions, and :func:`simulate_dataset`.
* :mod:`limbkit.sim.joint_chain`: simulated two-segment chains (a hinge, an arm with a 2-DoF elbow) with two
  sensors, for testing joint kinematics (:func:`simulate_hinge_chain`, :func:`simulate_arm_chain`,
  :class:`JointChainRecording`); their exact motion is :mod:`limbkit.sim.joint_chain_motion`.
"""

__all__ = ["JointChainRecording", "simulate_arm_chain", "simulate_dataset", "simulate_hinge_chain"]

_JOINT_CHAIN_NAMES = ("JointChainRecording", "simulate_arm_chain", "simulate_hinge_chain")


def __getattr__(name: str):
    # Loaded on first use so that ``import limbkit.sim`` does not load the simulator (numba, scipy, pandas).
    if name in _JOINT_CHAIN_NAMES:
        from limbkit.sim import joint_chain

        return getattr(joint_chain, name)
    raise AttributeError(f"module 'limbkit.sim' has no attribute {name!r}")


def simulate_dataset(out_dir, seed: int = 0, progress: bool = True):
    """Write the whole simulated BIDS dataset; see :func:`limbkit.sim.experiments.simulate_dataset`."""
    # Imported here so that ``import limbkit.sim`` does not load the simulator (numba, scipy, pandas).
    from limbkit.sim.experiments import simulate_dataset as _simulate_dataset

    return _simulate_dataset(out_dir, seed=seed, progress=progress)
