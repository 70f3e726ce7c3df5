"""Imported once by the fork server that grading processes are forked from
(:mod:`somabot.grading.task`): finds what the sandbox needs to know about this machine
-- whether bubblewrap starts, which shared libraries to bind -- so that every forked
grading process inherits the answer instead of asking ``ldd`` again."""

from somabot.grading.sandbox import problem

problem()
