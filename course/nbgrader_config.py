"""nbgrader configuration of the somabot course.

Run every nbgrader command from this directory (``cd course``), with the virtual
environment's ``bin/`` first on PATH (nbgrader runs ``alembic`` when it creates the
gradebook). The instructor's source notebooks live in ``../solutions/<assignment>/``
and the released student notebooks in ``../exercises/<assignment>/``; submissions,
autograded copies, feedback and the gradebook stay in this directory and are never
committed (see ``../.gitignore``).
"""

from nbconvert.preprocessors import ClearMetadataPreprocessor
from nbgrader.preprocessors import (
    AssignLatePenalties,
    CheckCellMetadata,
    ClearOutput,
    DeduplicateIds,
    LimitOutput,
    OverwriteCells,
    OverwriteKernelspec,
    SaveAutoGrades,
)

from somabot.grading.nbgrader_referee import (
    DropForeignMetadata,
    KeepCopiedAnswers,
    SandboxReferee,
)

c = get_config()  # noqa: F821 - provided by traitlets when nbgrader loads this file

c.CourseDirectory.course_id = "somabot"
# nbgrader joins root and these with os.path.join(root, "{nbgrader_step}/...") -- a
# relative step name is taken relative to the course root (this directory).
c.CourseDirectory.source_directory = "../solutions"
c.CourseDirectory.release_directory = "../exercises"

# `nbgrader validate` (the student's own run of the notebook) stops a cell after this
# many seconds; simulation cells run a MuJoCo program.
c.Execute.timeout = 120

# Before grading, nbgrader restores the instructor's cells; a copied, split or
# student-made answer cell stays an answer cell the referee runs in its place; cells
# whose nbgrader metadata the student made (a pasted test cell, an old schema) become
# plain cells instead of stopping the grading of the whole class.
c.Autograde.sanitize_preprocessors = [
    ClearOutput,
    KeepCopiedAnswers,
    DeduplicateIds,
    DropForeignMetadata,
    OverwriteKernelspec,
    OverwriteCells,
    CheckCellMetadata,
]

# Autograding never runs the submission in a kernel: the referee runs each question's
# answer cells itself, in a bubblewrap sandbox, on hidden cases, and writes each test
# cell's result for SaveAutoGrades (somabot.grading.nbgrader_referee).
c.Autograde.autograde_preprocessors = [
    SandboxReferee,
    ClearMetadataPreprocessor,
    LimitOutput,
    SaveAutoGrades,
    AssignLatePenalties,
    CheckCellMetadata,
]

# Collect takes a submission only from the account it names, at its files' own time,
# regular files only (somabot.grading.exchange; the hub's common config sets the rest).
c.ExchangeFactory.collect = "somabot.grading.exchange.StrictCollect"

# Released notebooks are plain exercises: no solution, no hidden test.
c.ClearSolutions.code_stub = {"python": "# YOUR CODE HERE\nraise NotImplementedError()"}
c.ClearSolutions.text_stub = "YOUR ANSWER HERE"
