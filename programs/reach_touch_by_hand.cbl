# REACHTOUCH written by hand: the optimal policy of the paper's Fig. 4, no learning.
# Open slots cycle through their compatible arms and hands (no procedural model).
robot dexter
import "reach_touch.cbl"

program reach_touch_by_hand {
    actions {
        saccade_track
        touch(f, hand) <| reach(x, arm)
    }
    state (saccade_track, reach, touch)
    policy {
        (X, X, X) => touch(f, hand) <| reach(x, arm)  # try first: is the object in view?
        (X, 0, -) => touch(f, hand) <| reach(x, arm)  # reaching, no contact yet
        (X, 0, 0) => touch(f, hand) <| reach(x, arm)  # contact: keep going until both converge
        (X, 1, 0) => touch(f, hand) <| reach(x, arm)
        (X, 1, -) => touch(f, hand) <| reach(x, arm)  # reach done without contact: again
        (X, -, -) => saccade_track                    # nothing in view: search for it
        # after saccade_track has found the object, the same with its predicate 1
        (1, 0, -) => touch(f, hand) <| reach(x, arm)
        (1, 0, 0) => touch(f, hand) <| reach(x, arm)
        (1, 1, 0) => touch(f, hand) <| reach(x, arm)
        (1, 1, -) => touch(f, hand) <| reach(x, arm)
        (1, -, -) => saccade_track
    }
    goal (_, _, 1)
    limit 20
}
