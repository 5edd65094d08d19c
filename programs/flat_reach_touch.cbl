# The "flat" REACHTOUCH baseline of the paper's s.4.2: no abstraction and no procedural
# policy. Every arm and hand option is its own concrete controller with its own state bit,
# and the discrete locale, scale and motion of the object stand in for the context features.
robot dexter
import "reach_touch.cbl"

program flat_reach_touch {
    actions {
        saccade_track
        reach(x_sat, arm_left) as reach_left
        reach(x_sat, arm_right) as reach_right
        reach(x_sat, arm_both) as reach_both
        touch(f_hand_left, hand_left) as touch_left
        touch(f_hand_right, hand_right) as touch_right
        touch(f_hand_both, hand_both) as touch_both
        touch(f_hand_left, hand_left) <| reach(x_sat, arm_left)
        touch(f_hand_right, hand_right) <| reach(x_sat, arm_right)
        touch(f_hand_both, hand_both) <| reach(x_sat, arm_both)
        reach(x_sat, arm_left) <| touch(f_hand_left, hand_left)
        reach(x_sat, arm_right) <| touch(f_hand_right, hand_right)
        reach(x_sat, arm_both) <| touch(f_hand_both, hand_both)
    }
    state (saccade_track, reach_left, reach_right, reach_both, touch_left, touch_right, touch_both, locale, scale, motion)
    reward 1 at (_, _, _, _, 1, _, _, _, _, _)
    reward 1 at (_, _, _, _, _, 1, _, _, _, _)
    reward 1 at (_, _, _, _, _, _, 1, _, _, _)
    goal (_, _, _, _, 1, _, _, _, _, _)
    goal (_, _, _, _, _, 1, _, _, _, _)
    goal (_, _, _, _, _, _, 1, _, _, _)
    limit 30
    learn qlearning(alpha = 0.1, gamma = 0.8, epsilon = 0.2)
}
