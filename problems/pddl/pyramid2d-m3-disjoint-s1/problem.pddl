; MORT instance "pyramid2d-m3-disjoint-s1", 6 objects: problem (lifted encoding, made by mortplan)
; PDDL name = object id:
;   o-o0 = "o0"
;   o-o1 = "o1"
;   o-o2 = "o2"
;   o-o3 = "o3"
;   o-o4 = "o4"
;   o-o5 = "o5"
(define (problem mort-pyramid2d-m3-disjoint-s1)
  (:domain mort)
  (:objects
    o-o0 - block
    o-o1 - block
    o-o2 - block
    o-o3 - block
    o-o4 - block
    o-o5 - block
  )
  (:init
    (at-start o-o0)
    (at-start o-o1)
    (at-start o-o2)
    (at-start o-o3)
    (at-start o-o4)
    (at-start o-o5)
    (start-over-start o-o3 o-o0)
    (start-over-start o-o3 o-o1)
    (start-over-start o-o4 o-o1)
    (start-over-start o-o4 o-o2)
    (start-over-start o-o5 o-o1)
    (start-over-start o-o5 o-o3)
    (start-over-start o-o5 o-o4)
    (goal-over-goal o-o0 o-o1)
    (goal-over-goal o-o0 o-o5)
    (goal-over-goal o-o2 o-o0)
    (goal-over-goal o-o2 o-o4)
    (goal-over-goal o-o2 o-o5)
    (goal-over-goal o-o4 o-o3)
    (goal-over-goal o-o4 o-o5)
    (goal-rests-on o-o0 o-o1)
    (goal-rests-on o-o0 o-o5)
    (goal-rests-on o-o2 o-o0)
    (goal-rests-on o-o2 o-o4)
    (goal-rests-on o-o4 o-o3)
    (goal-rests-on o-o4 o-o5)
  )
  (:goal (and
    (at-goal o-o0)
    (at-goal o-o1)
    (at-goal o-o2)
    (at-goal o-o3)
    (at-goal o-o4)
    (at-goal o-o5)
  ))
)
