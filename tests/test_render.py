"""mortplan render: picture sizes, frame counts, which part of a frame changes with each move,
red marks on unstable steps, byte-identical re-renders, refusals that write nothing, speed at 60+."""

from __future__ import annotations

import json
import os
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest
from PIL import Image

import mortplan
from mortplan.cli import main
from mortplan.errors import InputError
from mortplan.model.geometry import Placed, Pose, Shape
from mortplan.model.instance import Instance, Loc, MortObject
from mortplan.model.plan import Move
from mortplan.render import (
    DPI,
    FRAME_FIGSIZE,
    INSTANCE_FIGSIZE,
    IllegalPlanError,
    object_color,
    render_instance,
    render_plan,
)
from mortplan.render.scene import Item, paint_order

CUBE = Shape.make_box(1, 1, 1)
FRAME_PX = (round(FRAME_FIGSIZE[0] * DPI), round(FRAME_FIGSIZE[1] * DPI))
INSTANCE_PX = (round(INSTANCE_FIGSIZE[0] * DPI), round(INSTANCE_FIGSIZE[1] * DPI))


def stack_apart() -> tuple[Instance, tuple[Move, ...]]:
    """b on a, c alone; all go to spots far to the right (b again on a): direct, buffer and from-buffer moves."""
    objs = (
        MortObject("a", CUBE, Pose(0, 0, 0.5), Pose(5, 0, 0.5)),
        MortObject("b", CUBE, Pose(0, 0, 1.5), Pose(5, 0, 1.5)),
        MortObject("c", CUBE, Pose(0, 2, 0.5), Pose(5, 2, 0.5)),
    )
    moves = (
        Move("c", Loc.START, Loc.GOAL),
        Move("b", Loc.START, Loc.BUFFER),
        Move("a", Loc.START, Loc.GOAL),
        Move("b", Loc.BUFFER, Loc.GOAL),
    )
    return Instance("stack-apart", objs), moves


def pixels(path: Path) -> np.ndarray:
    with Image.open(path) as im:
        return np.asarray(im.convert("RGB")).astype(int)


def changed(a: np.ndarray, b: np.ndarray, x0: float, x1: float, y0: float, y1: float) -> bool:
    """Whether any pixel differs inside the box given in figure fractions (y from the top)."""
    h, w, _ = a.shape
    box = (slice(int(y0 * h), int(y1 * h)), slice(int(x0 * w), int(x1 * w)))
    return bool(np.any(a[box] != b[box]))


# the table panel and the buffer panel, below the caption lines and above the legend
TABLE = (0.02, 0.62, 0.14, 0.9)
BUFFER = (0.68, 0.98, 0.16, 0.88)


def test_instance_picture_size_and_byte_identical_rerender(tmp_path: Path) -> None:
    inst = mortplan.pyramid2d(3, "in-place", seed=1)
    render_instance(inst, tmp_path / "a.png")
    render_instance(inst, tmp_path / "b.png")
    with Image.open(tmp_path / "a.png") as im:
        assert im.size == INSTANCE_PX
        assert not {"Software", "Creation Time", "date:create"} & set(im.info)
    assert (tmp_path / "a.png").read_bytes() == (tmp_path / "b.png").read_bytes()
    # start and goal differ (labels permuted), so the two halves of the picture differ
    px = pixels(tmp_path / "a.png")
    half = px.shape[1] // 2
    assert np.any(px[:, :half] != px[:, half : 2 * half])


def test_rerender_in_a_fresh_process_is_byte_identical(tmp_path: Path) -> None:
    """Another interpreter, another hash seed: the same bytes (no set order, no timestamps leak in)."""
    inst, _ = stack_apart()
    render_instance(inst, tmp_path / "here.png")
    code = (
        "import sys\n"
        "sys.path.insert(0, sys.argv[2])\n"
        "from test_render import stack_apart\n"
        "from mortplan.render import render_instance\n"
        "render_instance(stack_apart()[0], sys.argv[1])\n"
    )
    env = {**os.environ, "PYTHONHASHSEED": "12345", "MPLBACKEND": "TkAgg"}
    subprocess.run(
        [sys.executable, "-c", code, str(tmp_path / "there.png"), str(Path(__file__).parent)],
        check=True,
        env=env,
        timeout=120,
    )
    assert (tmp_path / "here.png").read_bytes() == (tmp_path / "there.png").read_bytes()


def test_plan_frames_change_exactly_where_the_plan_moves(tmp_path: Path) -> None:
    inst, moves = stack_apart()
    n = render_plan(inst, moves, f"{tmp_path}/frames/")
    assert n == len(moves) + 1
    names = sorted(p.name for p in (tmp_path / "frames").iterdir())
    assert names == [f"step-{k:03d}.png" for k in range(n)]
    frames = [pixels(tmp_path / "frames" / name) for name in names]
    assert all(f.shape == (FRAME_PX[1], FRAME_PX[0], 3) for f in frames)
    for k, m in enumerate(moves, start=1):
        before, after = frames[k - 1], frames[k]
        assert np.any(before != after), f"step {k} looks like step {k - 1}"
        assert changed(before, after, *TABLE), f"step {k} ({m}) must change the table"
        # the buffer panel changes when an object enters or leaves it, or loses the highlight of the last step
        touches_buffer = any(Loc.BUFFER in (mm.src, mm.dst) for mm in moves[max(0, k - 2) : k])
        assert changed(before, after, *BUFFER) == touches_buffer, f"step {k} ({m}): buffer panel"
    assert not changed(frames[0], frames[1], *BUFFER)  # the case above that proves the panel can stay put


def test_gif_has_one_frame_per_move_plus_start_and_is_deterministic(tmp_path: Path) -> None:
    inst = mortplan.pyramid2d(2, "in-place", seed=3)
    plan = mortplan.solve(inst, backend="naive")
    assert render_plan(inst, plan.moves, tmp_path / "a.gif") == len(plan.moves) + 1
    render_plan(inst, plan.moves, tmp_path / "b.gif")
    assert (tmp_path / "a.gif").read_bytes() == (tmp_path / "b.gif").read_bytes()
    with Image.open(tmp_path / "a.gif") as im:
        assert im.n_frames == len(plan.moves) + 1
        assert im.size == FRAME_PX
        frames = []
        for k in range(im.n_frames):
            im.seek(k)
            frames.append(np.asarray(im.convert("RGB")).astype(int))
    assert all(np.any(frames[k] != frames[k + 1]) for k in range(len(frames) - 1))


def is_red(px: np.ndarray) -> np.ndarray:
    return (px[..., 0] > 180) & (px[..., 1] < 90) & (px[..., 2] < 90)


def test_unstable_steps_are_marked_red_and_only_those(tmp_path: Path) -> None:
    inst, moves = stack_apart()
    render_plan(inst, moves[:3], f"{tmp_path}/f/", unstable_steps={2})
    for k in range(4):
        px = pixels(tmp_path / "f" / f"step-{k:03d}.png")
        border = np.concatenate([px[:4].reshape(-1, 3), px[-4:].reshape(-1, 3)])
        caption = px[8:45, 10:700]  # the caption line, which no object reaches
        if k == 2:
            assert is_red(border).mean() > 0.9 and is_red(caption).sum() > 200, f"step {k}"
        else:
            assert not is_red(border).any() and not is_red(caption).any(), f"step {k}"
    with pytest.raises(ValueError, match=r"0\.\.4, got \[5\]"):
        render_plan(inst, moves, f"{tmp_path}/g/", unstable_steps={5})


def test_illegal_plan_is_refused_with_the_move_and_nothing_written(tmp_path: Path) -> None:
    inst, _ = stack_apart()
    bad = (Move("a", Loc.START, Loc.BUFFER),)  # b still lies on a
    for out in (tmp_path / "x.gif", f"{tmp_path}/d/"):
        with pytest.raises(IllegalPlanError, match=r"move 1 .*'b' lies over it"):
            render_plan(inst, bad, out)
    assert list(tmp_path.iterdir()) == []
    with pytest.raises(InputError, match="expected a .gif file or a directory"):
        render_plan(inst, (), tmp_path / "x.png")


def test_rerender_into_a_directory_drops_stale_frames_only(tmp_path: Path) -> None:
    inst, moves = stack_apart()
    out = tmp_path / "f"
    render_plan(inst, moves[:2], f"{out}/")
    (out / "notes.txt").write_text("mine")
    assert render_plan(inst, moves[:1], out) == 2  # an existing directory, no trailing slash
    assert sorted(p.name for p in out.iterdir()) == ["notes.txt", "step-000.png", "step-001.png"]


def test_colours_are_per_id_and_tell_60_ids_apart() -> None:
    ids = [f"o{k}" for k in range(60)]
    cols = np.array([object_color(i) for i in ids])
    assert np.all((0 <= cols) & (cols <= 1))
    dist = np.linalg.norm(cols[:, None] - cols[None, :], axis=-1)
    np.fill_diagonal(dist, 1.0)
    assert dist.min() > 0.03
    # neighbours in numbering (often neighbours in a pile) are clearly different
    assert min(np.linalg.norm(cols[k] - cols[k + 1]) for k in range(59)) > 0.2


def test_painter_order_puts_a_near_cube_after_a_long_slab_whose_centre_is_nearer() -> None:
    """Ordering by centre distance would draw the cube first and let the slab cover it."""
    slab = Item("slab", Placed(Shape.make_box(10, 1, 0.2), Pose(5, 0, 0.1)))
    cube = Item("cube", Placed(CUBE, Pose(9, -1.5, 0.5)))
    on_top = Item("top", Placed(CUBE, Pose(5, 0, 0.7)))
    eye = np.array([-5.0, -10.0, 6.0])
    everywhere = [(np.zeros((1, 2)), (0.0, 0.0, 1.0, 1.0))] * 3
    assert np.linalg.norm(np.array([9, -1.5, 0.5]) - eye) > np.linalg.norm(np.array([5, 0, 0.1]) - eye)
    order = paint_order([cube, slab, on_top], eye, everywhere)
    assert order.index(1) < order.index(0)  # slab before the cube in front of it
    assert order.index(1) < order.index(2)  # slab before the cube resting on it


def test_a_60_object_pile_renders_quickly(tmp_path: Path) -> None:
    inst = mortplan.pyramid2d(11, "in-place", seed=2)  # 66 objects
    assert len(inst) >= 60
    t0 = time.perf_counter()
    render_instance(inst, tmp_path / "pile.png")
    elapsed = time.perf_counter() - t0
    assert elapsed < 15, f"{elapsed:.1f} s"
    with Image.open(tmp_path / "pile.png") as im:
        assert im.size == INSTANCE_PX


def test_boxes_with_yaw_and_polygon_prisms_render(tmp_path: Path) -> None:
    hexagon = tuple((0.5 * np.cos(k * np.pi / 3), 0.5 * np.sin(k * np.pi / 3)) for k in range(6))
    ell = ((0, 0), (1.2, 0), (1.2, 0.4), (0.4, 0.4), (0.4, 1.2), (0, 1.2))
    slab = Shape.make_box(3, 2, 0.4)
    objs = (
        MortObject("slab", slab, Pose(0, 0, 0.2, 0.5), Pose(5, 0, 0.2)),
        MortObject("hex", Shape.make_prism(hexagon, 0.8), Pose(0.3, 0.2, 0.8), Pose(5, 0, 0.8)),
        MortObject("ell", Shape.make_prism(ell, 0.5), Pose(-2.5, 1, 0.25, 0.3), Pose(-2.5, 1, 0.25, 0.3)),
    )
    inst = Instance("shapes", objs)
    moves = (Move("hex", Loc.START, Loc.BUFFER), Move("slab", Loc.START, Loc.GOAL), Move("hex", Loc.BUFFER, Loc.GOAL))
    render_instance(inst, tmp_path / "s.png")
    assert render_plan(inst, moves, f"{tmp_path}/s/") == 4
    frames = [pixels(tmp_path / "s" / f"step-{k:03d}.png") for k in range(4)]
    assert all(changed(frames[k], frames[k + 1], *TABLE) for k in range(3))


# --- the command ---------------------------------------------------------------------------


def write(path: Path, data: object) -> Path:
    path.write_text(json.dumps(data))
    return path


def seesaw(tmp_path: Path) -> tuple[Path, Path]:
    """A plank balanced on a cube by two counterweights; lifting one off first tips it."""
    inst = {
        "format": "mort-instance/1",
        "name": "seesaw",
        "objects": [
            {"id": "A", "size": [1, 1, 1], "start": [0, 0, 0.5], "goal": [6, 0, 0.5]},
            {"id": "P", "size": [3, 1, 0.2], "start": [0, 0, 1.1], "goal": [6, 2, 0.1]},
            {"id": "C", "size": [1, 1, 1], "start": [1.4, 0, 1.7], "goal": [4.5, -2, 0.5]},
            {"id": "D", "size": [1, 1, 1], "start": [-1.4, 0, 1.7], "goal": [7.5, -2, 0.5]},
        ],
    }
    order = [("D", "start", "buffer"), ("C", "start", "buffer"), ("P", "start", "buffer"), ("A", "start", "goal"),
             ("P", "buffer", "goal"), ("C", "buffer", "goal"), ("D", "buffer", "goal")]  # fmt: skip
    plan = {
        "format": "mort-plan/1",
        "instance": "seesaw",
        "planner": "hand",
        "status": "feasible",
        "moves": [{"object": o, "from": f, "to": t} for o, f, t in order],
    }
    return write(tmp_path / "seesaw.json", inst), write(tmp_path / "seesaw-plan.json", plan)


def test_cli_writes_picture_and_gif(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    inst, plan = seesaw(tmp_path)
    assert main(["render", str(inst), "-o", str(tmp_path / "p.png")]) == 0
    assert main(["render", str(inst), "--plan", str(plan), "-o", str(tmp_path / "p.gif")]) == 0
    out = capsys.readouterr().out
    assert "wrote" in out and "8 frames (7 moves)" in out
    with Image.open(tmp_path / "p.png") as im:
        assert im.size == INSTANCE_PX
    with Image.open(tmp_path / "p.gif") as im:
        assert im.n_frames == 8


def test_cli_physics_marks_the_step_that_tips_the_plank(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    inst, plan = seesaw(tmp_path)
    argv = ["render", str(inst), "--plan", str(plan), "--physics", "--checker", "static", "-o", f"{tmp_path}/f/"]
    assert main(argv) == 0
    assert "unstable after step(s) 1\n" in capsys.readouterr().out
    assert is_red(pixels(tmp_path / "f" / "step-001.png")[:4]).mean() > 0.9
    assert not any(is_red(pixels(tmp_path / "f" / f"step-{k:03d}.png")[:4]).any() for k in (0, 2, 3, 4, 5, 6, 7))


@pytest.mark.parametrize(
    ("case", "code", "message"),
    [
        ("missing instance", 2, "no such file"),
        ("plan for another instance", 2, "plan is for instance 'seesaw', not 'other'"),
        ("illegal plan", 1, "move 1 (1-based) is illegal: A: start -> buffer: it cannot be picked"),
        ("png with a plan", 2, "expected a .gif file or a directory"),
        ("gif without a plan", 2, "expected a .png file"),
        ("physics without a plan", 2, "--physics needs --plan"),
        ("unknown checker", 2, "--checker"),
    ],
)
def test_cli_refusals_print_one_line_and_write_nothing(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], case: str, code: int, message: str
) -> None:
    inst, plan = seesaw(tmp_path)
    out = tmp_path / "out"
    out.mkdir()
    argv = {
        "missing instance": ["render", str(tmp_path / "nope.json"), "-o", f"{out}/x.png"],
        "plan for another instance": ["render", str(write(tmp_path / "other.json", {**json.loads(inst.read_text()),
                                      "name": "other"})), "--plan", str(plan), "-o", f"{out}/x.gif"],
        "illegal plan": ["render", str(inst), "--plan", str(write(tmp_path / "bad.json", {
            **json.loads(plan.read_text()), "moves": [{"object": "A", "from": "start", "to": "buffer"}]})),
            "-o", f"{out}/x.gif"],
        "png with a plan": ["render", str(inst), "--plan", str(plan), "-o", f"{out}/x.png"],
        "gif without a plan": ["render", str(inst), "-o", f"{out}/x.gif"],
        "physics without a plan": ["render", str(inst), "--physics", "-o", f"{out}/x.png"],
        "unknown checker": ["render", str(inst), "--plan", str(plan), "--physics", "--checker", "abacus",
                            "-o", f"{out}/d/"],
    }[case]  # fmt: skip
    assert main(argv) == code
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and err.startswith("mortplan: error: ") and message in err, err
    assert list(out.iterdir()) == []
