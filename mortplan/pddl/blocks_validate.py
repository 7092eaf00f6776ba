"""Plan text checked under a blocksworld domain's own semantics by unified-planning's sequential validator.

The validator is independent of mortplan's rule book: it reads the domain file and the problem
(with the safe object names of :mod:`mortplan.pddl.blocksworld`) with unified-planning's PDDL
reader and simulates the plan action by action.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

from ..errors import InputError
from .blocksworld import BlocksProblem
from .plan_import import PlanImportError, parse_plan_lines


@dataclass(frozen=True)
class PlanVerdict:
    """Whether a plan is valid; if not, the 1-based number of the first inapplicable action (or None: the goal
    is not met) and a one-line reason."""

    ok: bool
    actions: int
    failed_action: int | None = None
    reason: str = ""

    def __str__(self) -> str:
        if self.ok:
            return f"valid: {self.actions} actions reach the goal (unified-planning's sequential plan validator)"
        return f"invalid: {self.reason}"


def read_plan_text(problem: BlocksProblem, text: str, source: str) -> list[tuple[int, str, tuple[str, ...]]]:
    """(line, action, args) of plan text, names checked against the domain and the problem (bad ones: InputError)."""
    try:
        steps = parse_plan_lines(text)
    except PlanImportError as e:
        raise InputError(f"{source}: {e}") from None
    d = problem.domain
    arity = {a.lower(): len(order) for a, order in d.actions.values()}
    out = []
    for lineno, action, args in steps:
        if action.lower() not in arity:
            raise InputError(f"{source}: line {lineno}: the domain has no action {action!r}")
        if len(args) != arity[action.lower()]:
            raise InputError(f"{source}: line {lineno}: {action} takes {arity[action.lower()]} arguments, got {len(args)}")
        for a in args:
            if problem.block(a) is None:
                raise InputError(f"{source}: line {lineno}: {a!r} is not a block of the problem")
        out.append((lineno, action, args))
    return out


def validate_plan(domain_text: str, problem: BlocksProblem, steps: list[tuple[str, tuple[str, ...]]]) -> PlanVerdict:
    """``steps`` (the domain's actions on the problem's blocks) checked by unified-planning's validator."""
    import warnings

    from unified_planning.engines.results import FailedValidationReason, ValidationResultStatus
    from unified_planning.environment import get_environment
    from unified_planning.io import PDDLReader
    from unified_planning.plans import ActionInstance, SequentialPlan
    from unified_planning.engines.plan_validator import SequentialPlanValidator

    env = get_environment()
    env.credits_stream = None
    up_problem = PDDLReader(env).parse_problem_string(domain_text, problem.safe_text)
    plan = []
    for action, args in steps:
        objs = [up_problem.object(problem.safe[problem.block(a)]) for a in args]  # type: ignore[index]
        plan.append(ActionInstance(up_problem.action(action.lower()), objs))
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        res = SequentialPlanValidator(environment=env).validate(up_problem, SequentialPlan(plan, env))
    if res.status is ValidationResultStatus.VALID:
        return PlanVerdict(True, len(steps))
    if res.reason is FailedValidationReason.INAPPLICABLE_ACTION:
        k = len(res.trace) if res.trace is not None else None
        a, args = steps[k - 1] if k else ("?", ())
        return PlanVerdict(False, len(steps), k, f"action {k} ({' '.join((a, *args))}) is not applicable")
    # unified-planning names the whole goal conjunction; name the first fact that is not met
    from .blocksworld import replay

    why = replay(problem, steps) or "unified-planning reports unsatisfied goals"
    return PlanVerdict(False, len(steps), None, f"the plan does not reach the goal: {why}")


def validate_file(domain_path: str | Path, problem: BlocksProblem, plan_path: str | Path) -> tuple[PlanVerdict, list[int]]:
    """Read plan text from ``plan_path`` and validate it; also return each action's line number."""
    try:
        text = Path(plan_path).read_text(encoding="utf-8")
    except (OSError, UnicodeDecodeError) as e:
        raise InputError(f"{plan_path}: cannot read the plan: {e}") from None
    domain_text = Path(domain_path).read_text(encoding="utf-8")
    steps = read_plan_text(problem, text, str(plan_path))
    verdict = validate_plan(domain_text, problem, [(a, args) for _, a, args in steps])
    return verdict, [ln for ln, _, _ in steps]
