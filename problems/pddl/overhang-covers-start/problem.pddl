; MORT instance "overhang-covers-start", 3 objects: problem (lifted encoding, made by mortplan)
; PDDL name = object id:
;   o-q = "q"
;   o-p = "p"
;   o-j = "j"
(define (problem mort-overhang-covers-start)
  (:domain mort)
  (:objects
    o-q - block
    o-p - block
    o-j - block
  )
  (:init
    (at-goal o-q)
    (at-start o-p)
    (at-start o-j)
    (goal-over-start o-p o-q)
    (goal-over-start o-p o-j)
    (goal-over-goal o-p o-q)
    (goal-rests-on o-p o-q)
  )
  (:goal (and
    (at-goal o-q)
    (at-goal o-p)
    (at-goal o-j)
  ))
)
