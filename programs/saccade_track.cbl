# SACCADETRACK (paper s.2.2.4, Fig. 1): move the pan/tilt head to where the visual feature was
# seen before, then centre the feature on the image plane.
robot dexter

potential saccade : theta -> theta = quadratic(reference = sampled)
potential track   : q -> theta     = quadratic(reference = center)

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
