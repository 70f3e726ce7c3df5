"""The scene format: built-in scenes, parts of several cells, and clear errors."""

import json

import numpy as np
import pytest

from somabot.errors import InputError
from somabot.rotation.orientations import from_quaternion, orientation
from somabot.sim import scene as S


def test_builtin_scenes():
    assert {"ab", "interim"} <= set(S.builtin_names())
    ab = S.load("ab")
    assert ab.part("cube").position == (300, -173.2, 10)
    interim = S.load("interim")
    assert [f.name for f in interim.fixtures] == ["pedestal"]


@pytest.mark.parametrize("n", range(1, 25))
def test_orientation_number_sets_the_arrow(n):
    p = S.part_from_dict({"name": "c", "position": [300, 0, 10], "orientation": n})
    assert np.allclose(from_quaternion(p.quaternion), orientation(n).matrix, atol=1e-12)


def test_yaw_turns_about_vertical():
    p = S.part_from_dict({"name": "c", "position": [300, 0, 10], "orientation": 1, "yaw": 90})
    assert np.allclose(p.rotation, [[0, -1, 0], [1, 0, 0], [0, 0, 1]], atol=1e-12)


def test_cell_centres_of_a_piece():
    p = S.part_from_dict({"name": "L", "position": [200, 0, 10],
                          "cells": [[0, 0, 0], [1, 0, 0], [0, 1, 0]], "marked": [0, 1, 0]})
    assert np.allclose(p.cell_centres(), [[200, -20, 10], [220, -20, 10], [200, 0, 10]])


@pytest.mark.parametrize(
    "doc, fragment",
    [
        ({"parts": [{"name": "c"}]}, "has no position"),
        ({"parts": [{"name": "c", "position": [1, 2]}]}, "list of 3 numbers"),
        ({"parts": [{"name": "c", "position": [300, 0, 10], "orientation": 25}]}, "1-24"),
        ({"parts": [{"name": "c", "position": [300, 0, 2]}]}, "into the table"),
        ({"parts": [{"name": "c", "position": [300, 0, 10], "colour": 1}]}, "unknown field"),
        ({"parts": [{"name": "a", "position": [300, 0, 10]},
                    {"name": "b", "position": [310, 0, 10]}]}, "overlap"),
        ({"parts": [{"name": "a", "position": [300, 0, 10]},
                    {"name": "a", "position": [200, 0, 10]}]}, "two parts are named"),
        ({"parts": [{"name": "L", "position": [300, 0, 10], "cells": [[0, 0, 0], [2, 0, 0]]}]},
         "face-connected"),
        ({"parts": [{"name": "L", "position": [300, 0, 10], "cells": [[0, 0, 0], [1, 0, 0]]}]},
         r"\+X face"),
        ({"parts": [{"name": "c", "position": [300, 0, 10], "friction": 0}]}, "positive"),
        ({"pedestals": True}, "unknown field"),
    ],
)
def test_errors(doc, fragment, tmp_path):
    f = tmp_path / "s.json"
    f.write_text(json.dumps(doc))
    with pytest.raises(InputError, match=fragment) as err:
        S.load(f)
    assert "s.json" in str(err.value)


def test_missing_and_malformed_files(tmp_path):
    with pytest.raises(InputError, match="no scene file 'nope'.*built-in scenes: ab"):
        S.load("nope")
    f = tmp_path / "bad.json"
    f.write_text("{parts: }")
    with pytest.raises(InputError, match="not valid JSON"):
        S.load(f)


def test_gap_shrinks_the_cells_not_the_grid(tmp_path):
    import mujoco

    from somabot.sim.model import build_scene

    doc = {"gap": 0.5, "parts": [
        {"name": "L", "position": [250, 0, 9.75], "cells": [[0, 0, 0], [1, 0, 0]],
         "marked": [1, 0, 0]}]}
    f = tmp_path / "gap.json"
    f.write_text(json.dumps(doc))
    sc = S.load(f)
    assert sc.gap == 0.5 and sc.cell_size == 19.5
    assert np.allclose(sc.parts[0].cell_centres(), [[230, 0, 9.75], [250, 0, 9.75]])
    m = build_scene(sc)
    body = m.body("L").id
    boxes = [g for g in range(m.ngeom) if m.geom_bodyid[g] == body and m.geom_contype[g]]
    assert np.allclose(m.geom_size[boxes] * 2000, 19.5)
    assert np.allclose(sorted(m.geom_pos[g][0] * 1000 for g in boxes), [-20, 0])
    assert m.geom_type[boxes[0]] == mujoco.mjtGeom.mjGEOM_BOX
    with pytest.raises(InputError, match="gap must be in"):
        S.Scene(gap=15)


def test_scene_file_parts_with_gap_axes_and_a_hidden_arrow():
    from somabot.sim.scene import from_dict

    l_piece = {"name": "L", "cells": [[0, 0, 0], [1, 0, 0], [2, 0, 0], [0, 1, 0]],
               "position": [300, 0, 10]}
    with pytest.raises(InputError, match=r"\+X face .* is covered"):
        from_dict({"parts": [l_piece]})
    scene = from_dict({"gap": 1.0, "parts": [l_piece | {"hidden_arrow": True,
                                                        "gap_axes": [True, True, False]}]})
    assert scene.part("L").gap_axes == (True, True, False)
    assert from_dict(scene.to_dict()) == scene  # the written form reads back the same
    assert scene.to_dict()["parts"][0]["hidden_arrow"] is True
    for bad in ({"hidden_arrow": True, "gap_axes": [True, False]},
                {"hidden_arrow": True, "gap_axes": [1, 0, 1]}, {"hidden_arrow": "yes"}):
        with pytest.raises(InputError, match="gap_axes|hidden_arrow"):
            from_dict({"parts": [l_piece | bad]})


@pytest.mark.parametrize("fields, fragment", [
    ({"name": "a b"}, "letters, digits"),
    ({"quaternion": [1, 0, 0, 0], "orientation": 2}, "not both"),
    ({"quaternion": [0, 0, 0, 0]}, "quaternion is zero"),
    ({"yaw": "north"}, "yaw must be a number"),
    ({"cells": [[0, 0, 0]], "marked": [1, 0, 0]}, "not one of its cells"),
    ({"density": True}, "density must be a positive number"),
    ({"color": [0.5, 0.5, 2]}, "color components"),
])
def test_part_errors_name_the_part_and_the_field(fields, fragment):
    with pytest.raises(InputError, match=fragment):
        S.part_from_dict({"name": "c", "position": [300, 0, 10]} | fields)


def test_a_part_from_every_field():
    p = S.part_from_dict({"name": "c", "position": [300, 0, 10], "quaternion": [2, 0, 0, 0],
                          "friction": 0.5, "density": 800, "color": [0.1, 0.2, 0.3]})
    assert p.quaternion == (1.0, 0.0, 0.0, 0.0)  # normalised
    assert (p.friction, p.density, p.color) == (0.5, 800.0, (0.1, 0.2, 0.3))
    assert p.cells == ((0, 0, 0),) and p.marked == (0, 0, 0)
