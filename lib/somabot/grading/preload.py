"""Imported once by the fork server that grading processes are forked from
(:mod:`somabot.grading.task`): what every grading process would otherwise find again for
itself, found once here and inherited by each fork --

* what the sandbox needs to know about this machine (whether bubblewrap starts, which
  shared libraries to bind: :func:`~somabot.grading.sandbox.problem`, which also runs
  one sandbox through);
* the notebook validators: nbformat compiles its JSON schema on first use and
  jsonschema builds its checkers, about 0.3 s that each graded notebook's first
  validation would pay again;
* what grading imports only when it runs: the modules the questions import inside
  their functions (:data:`LAZY`; a test reads them from the questions' source) and the
  gradebook's SQLite dialect, which SQLAlchemy loads with the first engine.
"""

import importlib

import nbformat
from nbgrader.nbgraderformat import MetadataValidator

from somabot.grading.sandbox import problem

#: Imported inside the questions' functions, or by the first gradebook engine.
LAZY = ("numpy.ma", "sqlalchemy.dialects.sqlite", "somabot.assembly.figures",
        "somabot.grading.programs", "somabot.grading.rotation_references",
        "somabot.grading.variants", "somabot.robot.language", "somabot.robot.motions",
        "somabot.robot.rotate", "somabot.rotation.orientations", "somabot.sim.rotate",
        "somabot.sim.run", "somabot.sim.scene")

problem()
for _name in LAZY:
    importlib.import_module(_name)


def _warm_validators() -> None:
    meta = {"grade": True, "solution": False, "locked": True, "points": 1,
            "grade_id": "warm", "schema_version": MetadataValidator.schema_version}
    nb = nbformat.v4.new_notebook(cells=[
        nbformat.v4.new_code_cell("assert True", metadata={"nbgrader": meta})])
    nbformat.validate(nb)
    MetadataValidator().validate_nb(nb)


_warm_validators()
