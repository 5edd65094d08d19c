# Programs shaped like those of programs/, for the planar test robot (robots/planar).
robot planar

potential reach   : x -> theta     = quadratic()
potential touch   : f -> theta     = quadratic(reference = 2.0)
potential track   : q -> theta     = quadratic(reference = center)
potential saccade : theta -> theta = quadratic(reference = sampled)

program saccade_track {
    actions {
        saccade(theta, head)
        track(q, head)
    }
    state (saccade, track)
    policy {
        (X, X) => track
        (_, -) => saccade
        (_, 0) => track
    }
    goal (_, 1)
    limit 20
}

program reach_only {
    actions {
        reach(x, arm)
    }
    state (reach)
    policy {
        (_) => reach
    }
    goal (1)
    limit 5
}

program reach_touch {
    actions {
        saccade_track
        touch(f, hand) <| reach(x, arm)
    }
    state (saccade_track, reach, touch)
    policy {
        (_, -, -) => saccade_track
        (_, _, _) => touch(f, hand) <| reach(x, arm)
    }
    reward 1 at (_, _, 1)
    goal (_, _, 1)
    limit 12
}

program short_search {
    actions {
        saccade(theta, head)
        track(q, head)
    }
    state (saccade, track)
    policy {
        (X, X) => track
        (_, -) => saccade
        (_, 0) => track
    }
    goal (_, 1)
    limit 2
}

program outer {
    actions {
        short_search
        reach(x, arm)
    }
    state (short_search, reach)
    policy {
        (X, _) => short_search
        (-, _) => reach
        (1, _) => reach
    }
    goal (_, 1)
    limit 4
}

program learn_reach_touch {
    actions {
        saccade_track
        reach(x, arm)
        touch(f, hand)
        touch(f, hand) <| reach(x, arm)
        reach(x, arm) <| touch(f, hand)
    }
    state (saccade_track, reach, touch)
    reward 1 at (_, _, 1)
    goal (_, _, 1)
    limit 12
    learn qlearning(alpha = 0.1, gamma = 0.8, epsilon = 0.2)
    procedural tree(features = [position, velocity, volume])
}

experiment planar_staged {
    program learn_reach_touch
    trials 2
    stage 6 episodes {
        scenes front, hidden
    }
    stage 4 episodes {
        scenes front, moving
    }
}
