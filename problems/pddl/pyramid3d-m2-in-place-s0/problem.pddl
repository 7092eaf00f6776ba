; MORT instance "pyramid3d-m2-in-place-s0", 5 objects: problem (lifted encoding, made by mortplan)
; PDDL name = object id:
;   o-o0 = "o0"
;   o-o1 = "o1"
;   o-o2 = "o2"
;   o-o3 = "o3"
;   o-o4 = "o4"
(define (problem mort-pyramid3d-m2-in-place-s0)
  (:domain mort)
  (:objects
    o-o0 - block
    o-o1 - block
    o-o2 - block
    o-o3 - block
    o-o4 - block
  )
  (:init
    (at-start o-o0)
    (at-start o-o1)
    (at-start o-o2)
    (at-start o-o3)
    (at-start o-o4)
    (start-over-start o-o4 o-o0)
    (start-over-start o-o4 o-o1)
    (start-over-start o-o4 o-o2)
    (start-over-start o-o4 o-o3)
    (goal-over-start o-o2 o-o0)
    (goal-over-start o-o2 o-o1)
    (goal-over-start o-o2 o-o3)
    (start-over-goal o-o4 o-o0)
    (start-over-goal o-o4 o-o1)
    (start-over-goal o-o4 o-o3)
    (goal-over-goal o-o2 o-o0)
    (goal-over-goal o-o2 o-o1)
    (goal-over-goal o-o2 o-o3)
    (goal-over-goal o-o2 o-o4)
    (start-collides-goal o-o0 o-o3)
    (start-collides-goal o-o1 o-o0)
    (start-collides-goal o-o2 o-o1)
    (start-collides-goal o-o3 o-o4)
    (start-collides-goal o-o4 o-o2)
    (goal-rests-on o-o2 o-o0)
    (goal-rests-on o-o2 o-o1)
    (goal-rests-on o-o2 o-o3)
    (goal-rests-on o-o2 o-o4)
  )
  (:goal (and
    (at-goal o-o0)
    (at-goal o-o1)
    (at-goal o-o2)
    (at-goal o-o3)
    (at-goal o-o4)
  ))
)
