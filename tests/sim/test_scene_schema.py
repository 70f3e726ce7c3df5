"""The scene file's JSON Schema: a valid schema, true to what the library writes and
reads, and its faults said as the rest of the scene reader says them."""

from __future__ import annotations

import json

import pytest
from hypothesis import given
from hypothesis import strategies as st
from jsonschema import Draft202012Validator

from somabot.errors import InputError
from somabot.sim import scene as S
from somabot.sim.scene_schema import check_structure, schema


def test_the_schema_is_a_valid_draft_2020_12_schema():
    Draft202012Validator.check_schema(schema())


def test_every_scene_the_library_ships_or_writes_fits_the_schema():
    from somabot.assembly.figures import builtin_figure
    from somabot.pipeline.execute import tray_scene
    from somabot.pipeline.plan import plan_assembly

    for name in S.builtin_names():
        doc = json.loads((S.DATA / f"{name}.json").read_text())
        check_structure(doc)
    written = tray_scene(plan_assembly(builtin_figure("cube"))).to_dict()
    check_structure(written | {"comment": "written by somabot plan"})
    assert S.from_dict(written) == tray_scene(plan_assembly(builtin_figure("cube")))


_cells = st.sets(st.tuples(st.integers(0, 2), st.integers(0, 2), st.integers(0, 0)),
                 min_size=1, max_size=4)


@given(cells=_cells, number=st.integers(1, 24), yaw=st.floats(-180, 180),
       friction=st.floats(0.1, 2), x=st.floats(150, 400))
def test_a_scene_the_library_reads_is_one_the_schema_accepts(cells, number, yaw, friction, x):
    """Whatever a part is, written by Scene.to_dict it fits the schema (the schema never
    refuses a scene the library reads) and reads back as the same scene."""
    cells = sorted(cells)
    try:
        part = S.part_from_dict({"name": "p", "position": [x, 0, 10 + 20 * 3],
                                 "cells": [list(c) for c in cells], "orientation": number,
                                 "yaw": yaw, "friction": friction, "hidden_arrow": True})
    except InputError:
        return  # not a part (cells apart): nothing to write
    doc = S.Scene((part,)).to_dict()
    check_structure(doc)
    assert S.from_dict(doc).parts == (part,)


@pytest.mark.parametrize("doc, said", [
    ({"parts": [{"name": "c"}]}, "part 'c' has no position: a list of 3 numbers"),
    ({"parts": [{"name": "c", "position": [1, "x", 3]}]},
     "part 'c': position must be a list of 3 numbers [x, y, z] (mm), got [1, 'x', 3]"),
    ({"parts": [{"name": "c", "position": [300, 0, 10], "colour": 1}]},
     "part 'c': unknown field(s) ['colour']"),
    ({"parts": [{"name": "c", "position": [1, 2, 3], "quaternion": [1, 0, 0, 0],
                 "yaw": 3}]}, "part 'c': give either quaternion or orientation (+ yaw)"),
    ({"fixtures": [{"center": [1, 2, 3]}]}, "fixture 1 has no size"),
    ({"parts": [{"position": [1, 2, 3], "cells": [[0, 0, 0], [0, 0, 0]]}]},
     "part 1: cells must be a non-empty list of distinct [i, j, k] cells"),
    ({"parts": {"a": 1}}, "parts must be a list of parts, got {'a': 1}"),
    ({"parts": [{"name": "c", "position": [1, 2, 3], "cells": [[0] * 3] * 9999}]},
     "got [[0, 0, 0], [0, 0, 0]"),
])
def test_a_fault_names_the_file_the_part_and_the_field(doc, said, tmp_path):
    f = tmp_path / "s.json"
    f.write_text(json.dumps(doc))
    with pytest.raises(InputError) as err:
        S.load(f)
    message = str(err.value)
    assert message.startswith(f"{f}: ") and said in message
    assert len(message) < 300 and "\n" not in message
