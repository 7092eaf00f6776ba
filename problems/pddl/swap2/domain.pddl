; MORT (multi-layer object rearrangement on a tabletop), lifted encoding.
; One domain for every instance; each problem file lists the blocks, the static
; geometry between their start and goal poses, and where each block is at first.
; The rule book and why this domain follows it: docs/pddl.md in mortplan.
; Plan cost is plan length (one move = one action); a move is one pick-n-place.
(define (domain mort)
  (:requirements :strips :typing :negative-preconditions :existential-preconditions)
  (:types block)
  (:predicates
    ; where a block is: exactly one holds at any time
    (at-start ?b - block)
    (at-goal ?b - block)
    (in-buffer ?b - block)
    ; static geometry (never about a block and itself)
    (start-over-start ?a - block ?b - block) ; a at its start lies over b at its start
    (goal-over-start ?a - block ?b - block) ; a at its goal lies over b at its start
    (start-over-goal ?a - block ?b - block) ; a at its start lies over b at its goal
    (goal-over-goal ?a - block ?b - block) ; a at its goal lies over b at its goal
    (start-collides-goal ?a - block ?b - block) ; a at its start collides with b at its goal
    (goal-rests-on ?a - block ?b - block) ; a at its goal rests on b at its goal
  )

  ; pick from the start pose (nothing on the table lies over it), put in the buffer
  (:action start-to-buffer
    :parameters (?o - block)
    :precondition (and
      (at-start ?o)
      (not (exists (?j - block) (and (at-start ?j) (start-over-start ?j ?o))))
      (not (exists (?j - block) (and (at-goal ?j) (goal-over-start ?j ?o)))))
    :effect (and (not (at-start ?o)) (in-buffer ?o)))

  ; pick from the start pose, place at the goal pose: nothing on the table collides
  ; with or lies over the goal pose, and every block it rests on there is at its goal
  (:action start-to-goal
    :parameters (?o - block)
    :precondition (and
      (at-start ?o)
      (not (exists (?j - block) (and (at-start ?j) (start-over-start ?j ?o))))
      (not (exists (?j - block) (and (at-goal ?j) (goal-over-start ?j ?o))))
      (not (exists (?j - block) (and (at-start ?j) (start-collides-goal ?j ?o))))
      (not (exists (?j - block) (and (at-start ?j) (start-over-goal ?j ?o))))
      (not (exists (?j - block) (and (at-goal ?j) (goal-over-goal ?j ?o))))
      (not (exists (?k - block) (and (goal-rests-on ?o ?k) (not (at-goal ?k))))))
    :effect (and (not (at-start ?o)) (at-goal ?o)))

  ; take from the buffer, place at the goal pose (same placement conditions)
  (:action buffer-to-goal
    :parameters (?o - block)
    :precondition (and
      (in-buffer ?o)
      (not (exists (?j - block) (and (at-start ?j) (start-collides-goal ?j ?o))))
      (not (exists (?j - block) (and (at-start ?j) (start-over-goal ?j ?o))))
      (not (exists (?j - block) (and (at-goal ?j) (goal-over-goal ?j ?o))))
      (not (exists (?k - block) (and (goal-rests-on ?o ?k) (not (at-goal ?k))))))
    :effect (and (not (in-buffer ?o)) (at-goal ?o)))

  ; pick from the goal pose (nothing on the table lies over it), put in the buffer
  (:action goal-to-buffer
    :parameters (?o - block)
    :precondition (and
      (at-goal ?o)
      (not (exists (?j - block) (and (at-start ?j) (start-over-goal ?j ?o))))
      (not (exists (?j - block) (and (at-goal ?j) (goal-over-goal ?j ?o)))))
    :effect (and (not (at-goal ?o)) (in-buffer ?o)))
)
