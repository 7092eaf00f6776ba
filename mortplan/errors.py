"""The one exception tree of mortplan.

The library raises these and never exits; only the CLI maps them to exit codes
(``InputError`` -> 2). Messages say where, what was expected and what was found.
"""

from __future__ import annotations

import sys
from collections.abc import Callable

#: where long-running parts report what they set aside or skipped (one line each)
Notify = Callable[[str], None]


def warn(msg: str) -> None:
    """The default :data:`Notify`: one ``mortplan: warning:`` line on stderr."""
    print(f"mortplan: warning: {msg}", file=sys.stderr, flush=True)


class MortError(Exception):
    """Base class of every error mortplan raises on purpose."""


class InputError(MortError):
    """A file, instance, plan or argument given by the user is malformed (exit code 2)."""


class InstanceError(InputError):
    """An instance is malformed or its arrangements are not well-formed."""


class PlanFormatError(InputError):
    """A plan file is malformed (as opposed to well-formed but illegal)."""


class UnknownPlannerError(InputError):
    """No planner is registered under the requested name."""


class PlannerBug(MortError):
    """A planner produced a plan that the shared validator refuses: a bug, never a result."""


class PlanTextError(InputError):
    """A plan file given by a user is not ``(action arg ...)`` lines, or names something unknown (bad input)."""


class SuiteError(InputError):
    """A suite file is malformed, or names something that does not exist."""


class IllegalPlanError(MortError):
    """A plan has a move the rule book forbids, so it is not drawn or executed (the CLI exits 1)."""


class PlanImportError(MortError):
    """An engine's plan names an action or object that the export does not know (an engine fault)."""
