; MORT instance "stays-base-swap", 3 objects: problem (lifted encoding, made by mortplan)
; PDDL name = object id:
;   o-base = "base"
;   o-x = "x"
;   o-y = "y"
(define (problem mort-stays-base-swap)
  (:domain mort)
  (:objects
    o-base - block
    o-x - block
    o-y - block
  )
  (:init
    (at-goal o-base)
    (at-start o-x)
    (at-start o-y)
    (start-over-start o-x o-base)
    (start-over-start o-y o-base)
    (goal-over-start o-x o-base)
    (goal-over-start o-y o-base)
    (start-over-goal o-x o-base)
    (start-over-goal o-y o-base)
    (goal-over-goal o-x o-base)
    (goal-over-goal o-y o-base)
    (start-collides-goal o-x o-y)
    (start-collides-goal o-y o-x)
    (goal-rests-on o-x o-base)
    (goal-rests-on o-y o-base)
  )
  (:goal (and
    (at-goal o-base)
    (at-goal o-x)
    (at-goal o-y)
  ))
)
