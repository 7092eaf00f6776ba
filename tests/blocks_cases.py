"""Random small blocksworld problems for the tests, written as PDDL by the tests themselves.

Start and goal states come from the generator's uniform sampler; the goal facts kept, the
domain (4 operators, IPC spelling; or 3 operators, ``on-table`` spelling) and the problem text
are chosen and written here, so the tests also cover goals the generator never writes.
"""

from __future__ import annotations

import random
from dataclasses import dataclass

from mortplan.scenarios.blocksworld import random_problem

DOMAIN_4OP = """(define (domain blocks)
  (:requirements :strips)
  (:predicates (on ?x ?y) (ontable ?x) (clear ?x) (handempty) (holding ?x))
  (:action pick-up :parameters (?x)
    :precondition (and (clear ?x) (ontable ?x) (handempty))
    :effect (and (not (ontable ?x)) (not (clear ?x)) (not (handempty)) (holding ?x)))
  (:action put-down :parameters (?x)
    :precondition (holding ?x)
    :effect (and (not (holding ?x)) (clear ?x) (handempty) (ontable ?x)))
  (:action stack :parameters (?x ?y)
    :precondition (and (holding ?x) (clear ?y))
    :effect (and (not (holding ?x)) (not (clear ?y)) (clear ?x) (handempty) (on ?x ?y)))
  (:action unstack :parameters (?x ?y)
    :precondition (and (on ?x ?y) (clear ?x) (handempty))
    :effect (and (holding ?x) (clear ?y) (not (clear ?x)) (not (handempty)) (not (on ?x ?y)))))
"""

DOMAIN_3OP = """(define (domain blocksworld)
  (:requirements :strips)
  (:predicates (clear ?x) (on-table ?x) (on ?x ?y))
  (:action move-b-to-b :parameters (?bm ?bf ?bt)
    :precondition (and (clear ?bm) (clear ?bt) (on ?bm ?bf))
    :effect (and (not (clear ?bt)) (not (on ?bm ?bf)) (on ?bm ?bt) (clear ?bf)))
  (:action move-b-to-t :parameters (?bm ?bf)
    :precondition (and (clear ?bm) (on ?bm ?bf))
    :effect (and (not (on ?bm ?bf)) (on-table ?bm) (clear ?bf)))
  (:action move-t-to-b :parameters (?bm ?bt)
    :precondition (and (clear ?bm) (clear ?bt) (on-table ?bm))
    :effect (and (not (clear ?bt)) (not (on-table ?bm)) (on ?bm ?bt))))
"""

GOAL_KINDS = ("complete", "ipc-partial", "random-partial")


@dataclass(frozen=True)
class Case:
    """One problem: blocks 0..n-1 (PDDL names b1..bn), start towers, goal facts, and its PDDL."""

    name: str
    n: int
    style: str
    start: tuple[tuple[int, ...], ...]
    goal_on: tuple[tuple[int, int], ...]
    goal_table: tuple[int, ...]

    @property
    def domain(self) -> str:
        return DOMAIN_4OP if self.style == "4-op" else DOMAIN_3OP

    @property
    def problem(self) -> str:
        table = "ontable" if self.style == "4-op" else "on-table"
        init = ["(handempty)"] if self.style == "4-op" else []
        for t in self.start:
            init.append(f"({table} b{t[0] + 1})")
            init += [f"(on b{t[h] + 1} b{t[h - 1] + 1})" for h in range(1, len(t))]
            init.append(f"(clear b{t[-1] + 1})")
        goal = [f"(on b{x + 1} b{y + 1})" for x, y in self.goal_on] + [f"({table} b{x + 1})" for x in self.goal_table]
        dom = "blocks" if self.style == "4-op" else "blocksworld"
        objs = " ".join(f"b{k + 1}" for k in range(self.n))
        return (f"(define (problem {self.name}) (:domain {dom}) (:objects {objs})\n"
                f" (:init {' '.join(init)})\n (:goal (and {' '.join(goal)})))\n")


def case(n: int, seed: int, kind: str, style: str) -> Case:
    rp = random_problem(n, seed)
    idx = {b: k for k, b in enumerate(rp.blocks)}
    start = tuple(tuple(idx[b] for b in t) for t in rp.start)
    on = [(idx[t[h]], idx[t[h - 1]]) for t in rp.goal for h in range(1, len(t))]
    table = [idx[t[0]] for t in rp.goal]
    if kind == "ipc-partial":
        table = []
    elif kind == "random-partial":
        rng = random.Random(f"drop-{n}-{seed}")
        on = [f for f in on if rng.random() < 0.6]
        table = [f for f in table if rng.random() < 0.4]
    return Case(f"t-n{n}-s{seed}-{kind}-{style}", n, style, start, tuple(on), tuple(table))


def cases(sizes: range, per_size: int) -> list[Case]:
    """``per_size`` problems of each size, cycling through the goal kinds and both domains."""
    out = []
    for n in sizes:
        for s in range(per_size):
            out.append(case(n, s, GOAL_KINDS[s % 3], "4-op" if s % 2 == 0 else "3-op"))
    return out
