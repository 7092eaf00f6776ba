; MORT instance "overhang-two-up", 3 objects: problem (lifted encoding, made by mortplan)
; PDDL name = object id:
;   o-q = "q"
;   o-p = "p"
;   o-a = "a"
(define (problem mort-overhang-two-up)
  (:domain mort)
  (:objects
    o-q - block
    o-p - block
    o-a - block
  )
  (:init
    (at-goal o-q)
    (at-goal o-p)
    (at-start o-a)
    (start-over-start o-p o-q)
    (start-over-start o-p o-a)
    (goal-over-start o-p o-q)
    (goal-over-start o-p o-a)
    (start-over-goal o-p o-q)
    (goal-over-goal o-p o-q)
    (goal-rests-on o-p o-q)
  )
  (:goal (and
    (at-goal o-q)
    (at-goal o-p)
    (at-goal o-a)
  ))
)
