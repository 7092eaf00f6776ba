; MORT instance "swap2", 2 objects: problem (lifted encoding, made by mortplan)
; PDDL name = object id:
;   o-a = "a"
;   o-b = "b"
(define (problem mort-swap2)
  (:domain mort)
  (:objects
    o-a - block
    o-b - block
  )
  (:init
    (at-start o-a)
    (at-start o-b)
    (start-collides-goal o-a o-b)
    (start-collides-goal o-b o-a)
  )
  (:goal (and
    (at-goal o-a)
    (at-goal o-b)
  ))
)
