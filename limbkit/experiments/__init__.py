"""What the notebooks compute from an experiment's recordings, beyond the algorithms they call.

Each module holds the pieces of one experiment (or of experiments sharing a protocol) that the notebooks would
otherwise define themselves: which estimate a device contributes, how its poses or repetitions are cut out of a
recording, how a session's segments are put into the trunk frame.
"""
