; MORT instance "pyramid2d-m2-in-place-s0", 3 objects: problem (lifted encoding, made by mortplan)
; PDDL name = object id:
;   o-o0 = "o0"
;   o-o1 = "o1"
;   o-o2 = "o2"
(define (problem mort-pyramid2d-m2-in-place-s0)
  (:domain mort)
  (:objects
    o-o0 - block
    o-o1 - block
    o-o2 - block
  )
  (:init
    (at-goal o-o0)
    (at-start o-o1)
    (at-start o-o2)
    (start-over-start o-o2 o-o0)
    (start-over-start o-o2 o-o1)
    (goal-over-start o-o1 o-o0)
    (start-over-goal o-o2 o-o0)
    (goal-over-goal o-o1 o-o0)
    (goal-over-goal o-o1 o-o2)
    (start-collides-goal o-o1 o-o2)
    (start-collides-goal o-o2 o-o1)
    (goal-rests-on o-o1 o-o0)
    (goal-rests-on o-o1 o-o2)
  )
  (:goal (and
    (at-goal o-o0)
    (at-goal o-o1)
    (at-goal o-o2)
  ))
)
