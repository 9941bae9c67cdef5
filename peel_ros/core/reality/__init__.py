"""The blind validation's "reality": an independently written simulator of the paper's sheet model
(section IV) and its own implementations of the unmodelled effects, used by ``peel gap validate``.

It shares no code with the diagnosis' effect library (``peel_ros.core.gap.effects``/``fit``) nor with the
nominal simulator's force code (``peel_ros.core.physics.sheet_kernel``/``sheet``); ``test/test_gap_reality.py``
walks these modules' imports and fails if one appears. Allowed: the typed configs (``params``), the tile
layout and the arm kinematics.

Modules: ``kernel`` (numba force + integrator loop), ``sheet`` (state, plate trajectory, recording),
``effects`` (actuation, bar/plate compliance, contact and sensing forms), ``cases`` (drawing cases and
writing their rosbag2 recordings).
"""

# the splits of the effect forms (reality.effects.FORMS): calibration forms may set the diagnosis' thresholds,
# the others never do; fresh, fresh2, fresh3, fresh4, fresh5, fresh6, fresh7, fresh8, fresh9, fresh10, fresh11,
# fresh12, fresh13, fresh14, fresh15, fresh16, fresh17, fresh18, fresh19 and fresh20 were written after diagnosis
# changes that had seen earlier splits (fresh10, fresh11, fresh12, fresh13, fresh14, fresh15, fresh16, fresh17, fresh18,
# fresh19 and fresh20 blind to the diagnosis' code and results)
SPLITS = ("calibration", "heldout", "fresh", "fresh2", "fresh3", "fresh4", "fresh5", "fresh6", "fresh7", "fresh8",
          "fresh9", "fresh10", "fresh11", "fresh12", "fresh13", "fresh14", "fresh15", "fresh16", "fresh17", "fresh18",
          "fresh19", "fresh20")
