"""``graspsim.sampling.staging`` and the table-pinch check: a plate, which no open gripper can
take at the table's centre, is staged at the edge, where the sampler finds grasps that pinch its
overhanging rim, never the table; an object the centre allows stays there."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest

from graspsim.assets.grippers import get_gripper
from graspsim.assets.objects import get_object
from graspsim.config import DEFAULT, StagingConfig
from graspsim.frames import pose7_to_matrix
from graspsim.sampling import closes_on_table, sample_grasps
from graspsim.sampling.staging import centre_allows_grasps, resolve_staging
from graspsim.scene import TABLE_TOP_Z
from graspsim.scene.staging import NEAR_EDGE_X

AUTO = replace(DEFAULT, staging=StagingConfig(spot="auto"))


@pytest.mark.parametrize(
    ("name", "spot"),
    [
        ("plate_side", "edge"),
        ("plate_dinner", "edge"),
        ("coke_can", "centre"),
        ("pan_small", "centre"),
    ],
)
def test_auto_stages_at_the_edge_exactly_what_the_centre_cannot_give(name, spot):
    resolved = resolve_staging(get_object(name), AUTO)
    assert resolved.staging.spot == spot
    assert resolved.staging.overhang_m == AUTO.staging.overhang_m


def test_another_hand_that_can_take_it_at_the_centre_keeps_it_there():
    # The panda's fingers are short and narrow, but a plate is 12 mm tall: none can.
    record = get_object("plate_side")
    assert not centre_allows_grasps(record, AUTO, get_gripper("panda"))
    assert centre_allows_grasps(get_object("mug_classic"), AUTO, get_gripper("panda"))


def test_a_staging_given_is_kept_as_it_is():
    record = get_object("coke_can")
    for spot in ("centre", "edge"):
        config = replace(DEFAULT, staging=StagingConfig(spot=spot, overhang_m=0.02))
        assert resolve_staging(record, config) is config


def test_plates_at_the_edge_get_sampled_grasps_of_their_overhanging_rim():
    record = get_object("plate_side")
    edge = resolve_staging(record, AUTO)
    grasps = sample_grasps(record, 12, seed=3, config=edge)
    assert len(grasps) == 12
    hand = get_gripper("tiago")
    spot = np.array([NEAR_EDGE_X - edge.staging.overhang_m + 0.1, 0.0, TABLE_TOP_Z])
    for transform in grasps.transforms():
        grasp_world = transform.copy()
        grasp_world[:3, 3] += spot
        assert grasp_world[0, 3] < NEAR_EDGE_X  # the pinch is where it overhangs
        assert abs(grasp_world[2, 0]) > 0.9  # closing across the rim: top and bottom faces
        assert not closes_on_table(grasp_world, hand)
    assert len(sample_grasps(record, 4, seed=3)) == 0  # the centre, as before: none


def test_a_hand_straddling_the_table_top_pinches_the_table():
    hand = get_gripper("tiago")
    # Approaching +x at the edge, closing vertically about the 40 mm top: a finger under it.
    straddle = pose7_to_matrix(
        np.array([NEAR_EDGE_X - 0.01, 0.0, TABLE_TOP_Z - 0.02, 0, 0.7071068, 0, 0.7071068])
    )
    assert closes_on_table(straddle, hand)
    clear = straddle.copy()
    clear[0, 3] = NEAR_EDGE_X - hand.pad_size_m[2] / 2 - 0.01  # pads wholly beyond the edge
    assert not closes_on_table(clear, hand)
    above = straddle.copy()
    above[2, 3] = TABLE_TOP_Z + hand.max_opening_m / 2 + 0.01  # over the table, not about it
    assert not closes_on_table(above, hand)


def test_no_grasp_sampled_at_the_centre_closes_on_the_table():
    # The check never removes a grasp at the centre: there a hand about the table is inside it.
    record = get_object("bowl_small")
    hand = get_gripper("tiago")
    grasps = sample_grasps(record, 16, seed=0, sampler="uniform")
    for transform in grasps.transforms():
        transform[:3, 3] += [0.0, 0.0, TABLE_TOP_Z]
        assert not closes_on_table(transform, hand)
