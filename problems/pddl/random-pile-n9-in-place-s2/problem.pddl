; MORT instance "random-pile-n9-in-place-s2", 9 objects: problem (lifted encoding, made by mortplan)
; PDDL name = object id:
;   o-o0 = "o0"
;   o-o1 = "o1"
;   o-o2 = "o2"
;   o-o3 = "o3"
;   o-o4 = "o4"
;   o-o5 = "o5"
;   o-o6 = "o6"
;   o-o7 = "o7"
;   o-o8 = "o8"
(define (problem mort-random-pile-n9-in-place-s2)
  (:domain mort)
  (:objects
    o-o0 - block
    o-o1 - block
    o-o2 - block
    o-o3 - block
    o-o4 - block
    o-o5 - block
    o-o6 - block
    o-o7 - block
    o-o8 - block
  )
  (:init
    (at-start o-o0)
    (at-start o-o1)
    (at-start o-o2)
    (at-start o-o3)
    (at-start o-o4)
    (at-start o-o5)
    (at-start o-o6)
    (at-start o-o7)
    (at-start o-o8)
    (goal-over-start o-o2 o-o7)
    (goal-over-start o-o3 o-o0)
    (goal-over-goal o-o2 o-o7)
    (goal-over-goal o-o3 o-o4)
    (start-collides-goal o-o0 o-o4)
    (start-collides-goal o-o3 o-o7)
    (start-collides-goal o-o4 o-o0)
    (start-collides-goal o-o5 o-o6)
    (start-collides-goal o-o6 o-o1)
    (start-collides-goal o-o8 o-o6)
    (goal-rests-on o-o2 o-o7)
    (goal-rests-on o-o3 o-o4)
  )
  (:goal (and
    (at-goal o-o0)
    (at-goal o-o1)
    (at-goal o-o2)
    (at-goal o-o3)
    (at-goal o-o4)
    (at-goal o-o5)
    (at-goal o-o6)
    (at-goal o-o7)
    (at-goal o-o8)
  ))
)
