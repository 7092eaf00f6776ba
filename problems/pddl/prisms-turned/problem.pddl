; MORT instance "prisms-turned", 4 objects: problem (lifted encoding, made by mortplan)
; PDDL name = object id:
;   o-ell = "ell"
;   o-c = "c"
;   o-tri = "tri"
;   o-flat = "flat"
(define (problem mort-prisms-turned)
  (:domain mort)
  (:objects
    o-ell - block
    o-c - block
    o-tri - block
    o-flat - block
  )
  (:init
    (at-start o-ell)
    (at-start o-c)
    (at-goal o-tri)
    (at-start o-flat)
    (start-over-start o-c o-ell)
    (goal-over-goal o-flat o-ell)
    (start-collides-goal o-ell o-c)
    (goal-rests-on o-flat o-ell)
  )
  (:goal (and
    (at-goal o-ell)
    (at-goal o-c)
    (at-goal o-tri)
    (at-goal o-flat)
  ))
)
