# REACHTOUCH (paper s.4): find the object, reach to it and touch it. The declarative policy is
# learned over abstract actions; the procedural policy psi(a, f) learns which arm and hand to
# bind from the object's position, velocity and volume.
robot dexter
import "saccade_track.cbl"

potential reach : x -> theta = quadratic()                 # the palm to the target
potential touch : f -> theta = quadratic(reference = 2.0)  # 2 N on each fingertip

program reach_touch {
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
    limit 30  # a run that has not touched after 30 actions ends
    learn qlearning(alpha = 0.1, gamma = 0.8, epsilon = 0.2)
    # pruned as C4.5 prunes: without it the final tree has ~50 cells fitted to stray outcomes,
    # with it ~6, the volume, velocity and side of Fig. 8 (docs/language.md, Parameters)
    procedural tree(features = [position, velocity, volume], min_samples_leaf = 4, ccp_alpha = 0.05)
}
