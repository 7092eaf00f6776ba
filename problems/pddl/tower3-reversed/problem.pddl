; MORT instance "tower3-reversed", 3 objects: problem (lifted encoding, made by mortplan)
; PDDL name = object id:
;   o-a = "a"
;   o-b = "b"
;   o-c = "c"
(define (problem mort-tower3-reversed)
  (:domain mort)
  (:objects
    o-a - block
    o-b - block
    o-c - block
  )
  (:init
    (at-start o-a)
    (at-goal o-b)
    (at-start o-c)
    (start-over-start o-b o-a)
    (start-over-start o-c o-a)
    (start-over-start o-c o-b)
    (goal-over-start o-a o-b)
    (goal-over-start o-b o-a)
    (start-over-goal o-b o-c)
    (start-over-goal o-c o-b)
    (goal-over-goal o-a o-b)
    (goal-over-goal o-a o-c)
    (goal-over-goal o-b o-c)
    (start-collides-goal o-a o-c)
    (start-collides-goal o-c o-a)
    (goal-rests-on o-a o-b)
    (goal-rests-on o-b o-c)
  )
  (:goal (and
    (at-goal o-a)
    (at-goal o-b)
    (at-goal o-c)
  ))
)
