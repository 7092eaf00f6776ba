"""The paper code's start_<n>_<k>.txt / goal_<n>_<k>.txt instances, read as they are."""

from __future__ import annotations

import pytest

from mortplan.bench.suites import folder_entries, load_suite
from mortplan.errors import InstanceError
from mortplan.model.geometry import Pose
from mortplan.model.upstream_format import find_pairs, read_pair, read_poses
from mortplan.scenarios import describe

# three cubes of side 0.6: two on the table, one on top of the first (z = 0.3 + 0.6)
START = "0: 0.796532, 0.143342, 0.3\n1: 2.0, 2.0, 0.3\n2: 0.8, 0.2, 0.9\n"
GOAL_IN_PLACE = "0: 2.0, 2.05, 0.3\n1: 0.8, 0.15, 0.3\n2: 2.1, 2.0, 0.9\n"
GOAL_APART = "0: 2.0, -2.0, 0.3\n1: 0.8, -3.0, 0.3\n2: 0.8, -3.1, 0.9\n"


def _pair(folder, n, k, start, goal):
    (folder / f"start_{n}_{k}.txt").write_text(start)
    (folder / f"goal_{n}_{k}.txt").write_text(goal)
    return folder / f"start_{n}_{k}.txt", folder / f"goal_{n}_{k}.txt"


def test_lines_are_cube_centers_kept_as_written(tmp_path):
    sp, gp = _pair(tmp_path, 3, 7, START, GOAL_IN_PLACE)
    inst = read_pair(sp, gp)
    assert inst.name == "upstream-rp3-7-inplace"
    assert inst.ids == ("0", "1", "2")
    o = inst.obj("0")
    assert o.start == Pose(0.796532, 0.143342, 0.3) and o.goal == Pose(2.0, 2.05, 0.3)
    assert o.shape.box == (0.6, 0.6) and o.shape.height == 0.6
    assert inst.obj("2").start.z == 0.9


def test_layout_is_read_off_the_geometry(tmp_path):
    sp, gp = _pair(tmp_path, 3, 1, START, GOAL_APART)
    inst = read_pair(sp, gp)
    assert inst.name == "upstream-rp3-1-disjoint"
    assert describe(inst) == ("random-pile", "disjoint", 1)


def test_blank_lines_and_spacing_are_tolerated(tmp_path):
    sp, gp = _pair(
        tmp_path, 3, 2, "\n  0 :0.796532,0.143342 , 0.3\n1: 2.0, 2.0, 0.3\n\n2: 0.8, 0.2, 0.9", GOAL_IN_PLACE
    )
    assert read_pair(sp, gp).obj("0").start == Pose(0.796532, 0.143342, 0.3)


@pytest.mark.parametrize(
    ("text", "message"),
    [
        ("0: 1.0, 2.0\n", "line 1 (object '0'): expected 3 numbers 'x, y, z', got '1.0, 2.0'"),
        ("0: 1.0, 2.0, 0.3\n0: 3.0, 2.0, 0.3\n", "line 2: duplicate object id '0'"),
        ("0 1.0 2.0 0.3\n", "line 1: expected 'id: x, y, z', got '0 1.0 2.0 0.3'"),
        ("0: 1.0, two, 0.3\n", "line 1 (object '0'): expected 3 numbers 'x, y, z', got '1.0, two, 0.3'"),
        ("\n\n", "no objects (expected one 'id: x, y, z' line per object)"),
    ],
)
def test_malformed_lines_say_file_and_line(tmp_path, text, message):
    p = tmp_path / "start_1_1.txt"
    p.write_text(text)
    with pytest.raises(InstanceError) as e:
        read_poses(p)
    assert str(e.value) == f"{p}: {message}"


def test_start_and_goal_must_list_the_same_objects(tmp_path):
    sp, gp = _pair(tmp_path, 3, 1, START, "0: 2.0, 2.0, 0.3\n1: 0.8, 0.15, 0.3\n5: 3.0, 3.0, 0.3\n")
    with pytest.raises(InstanceError, match=r"different objects \(only in start: \['2'\], only in goal: \['5'\]\)"):
        read_pair(sp, gp)


def test_a_floating_cube_is_refused_like_a_json_instance(tmp_path):
    sp, gp = _pair(tmp_path, 3, 1, START.replace("0.8, 0.2, 0.9", "0.8, 0.2, 1.0"), GOAL_IN_PLACE)
    with pytest.raises(InstanceError, match=r"objects\[2\] \('2'\)\.start: floats"):
        read_pair(sp, gp)


def test_a_folder_pairs_files_and_refuses_orphans(tmp_path):
    _pair(tmp_path, 3, 2, START, GOAL_APART)
    _pair(tmp_path, 3, 10, START, GOAL_IN_PLACE)
    _pair(tmp_path, 3, 1, START, GOAL_IN_PLACE)
    assert [p[0].name for p in find_pairs(tmp_path)] == ["start_3_1.txt", "start_3_2.txt", "start_3_10.txt"]
    (tmp_path / "goal_3_4.txt").write_text(GOAL_IN_PLACE)
    with pytest.raises(InstanceError, match="goal_3_4.txt: no matching start file start_3_4.txt"):
        find_pairs(tmp_path)


def test_folder_entries_mix_text_pairs_and_json(tmp_path):
    from mortplan import pyramid3d, save_instance

    _pair(tmp_path, 3, 4, START, GOAL_IN_PLACE)
    save_instance(pyramid3d(2, "disjoint", seed=3), tmp_path / "p.json")
    entries = folder_entries(tmp_path, load_suite("quick"))
    got = {(e.instance.name, e.scenario, e.layout, e.seed) for e in entries}
    assert got == {
        ("upstream-rp3-4-inplace", "random-pile", "in-place", 4),
        ("pyramid3d-m2-disjoint-s3", "pyramid3d", "disjoint", 3),
    }
