"""The examples of LANGUAGE.md s.3-6, written out as one program (their potentials, programs
and experiment together). They must check clean."""

SPEC_PROGRAM = """\
robot dexter

potential reach   : x -> theta     = quadratic()
potential touch   : f -> theta     = quadratic(reference = 2.0)
potential track   : q -> theta     = quadratic(reference = center)
potential saccade : theta -> theta = quadratic(reference = sampled)

program saccade_track {
    actions { saccade(theta, head)   track(q, head) }
    state (saccade, track)
    policy {
        (X, X) => track            # look first
        (_, -) => saccade          # no feature in view: move the head to a sampled configuration
        (_, 0) => track            # feature in view: centre it
    }
    goal (_, 1)
    limit 20                          # at most 20 action executions per run
}

program reach_touch {
    actions {
        saccade_track
        reach(x, arm)  touch(f, hand)
        touch(f, hand) <| reach(x, arm)
        reach(x, arm) <| touch(f, hand)
    }
    state (saccade_track, reach, touch)
    reward 1 at (_, _, 1)
    goal (_, _, 1)
    learn qlearning(alpha = 0.1, gamma = 0.8, epsilon = 0.2)
    procedural tree(features = [position, velocity, volume])
}

program actions_of_s4 {
    actions {
        reach(x, arm)                     # abstract action a(phi, t_in, t_out): resources open
        reach(x_sat, arm_left)            # concrete controller c(phi, sigma, tau)
        touch(f, hand) <| reach(x, arm)   # touch subject-to reach
        saccade(theta, head) <| touch(f, hand) <| reach(x, arm)
        saccade_track                     # a program, used as one action
        reach(x_sat, arm_right) as reach_r # names this controller's predicate for `state`
    }
    state (reach_r, saccade_track, locale)
    learn qlearning()
}

experiment staged {
    program reach_touch
    trials 100
    stage 30 episodes {
        scenes small_front, small_hidden
        only arm_left, hand_left
    }
    stage 170 episodes {
        scenes large_center, small_left, small_right, small_left_moving_right, small_right_moving_left
    }
}
"""
