# The simulated experiments of the paper's s.4.2 (Fig. 5), 100 trials each.
robot dexter
import "reach_touch.cbl"
import "reach_touch_by_hand.cbl"
import "flat_reach_touch.cbl"

# Staged: learn the declarative policy with the left arm and hand on a small object in front or
# out of view, then open the context to both arms, both hands and the rich scenes.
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

# Concurrent: the rich context from the start; declarative and procedural policies learned
# together.
experiment concurrent {
    program reach_touch
    trials 100
    stage 200 episodes {
        scenes large_center, small_left, small_right, small_left_moving_right, small_right_moving_left
    }
}

# Flat: the baseline without abstraction, on the same rich scenes.
experiment flat {
    program flat_reach_touch
    trials 100
    stage 200 episodes {
        scenes large_center, small_left, small_right, small_left_moving_right, small_right_moving_left
    }
}

# The staged protocol as the robot ran it (Fig. 6): 25 episodes with a small ball in reach of the
# left hand (in front, or in reach but out of the head's first view), then the rich stage.
# Exploration was turned off after the first stage:
#   cbl learn programs/experiments.cbl --experiment on_robot --trials 10 --explore-off-after 25 \
#       --reference STAGED_RUN/curves.csv --out DIR
# With small_front alone the first stage never needs SACCADETRACK, and greedy from then on the
# learner never finds it for the rich scenes that start out of view (small_left, and a ball
# moving left leaves the view): kinematic plant, 4 trials, 10.4 transitions per rich episode
# and 53-60 % goals there, against 6.0 and 100 % with small_hidden in the first stage.
experiment on_robot {
    program reach_touch
    trials 10
    stage 25 episodes {
        scenes small_front, small_hidden
        only arm_left, hand_left
    }
    stage 175 episodes {
        scenes large_center, small_left, small_right, small_left_moving_right, small_right_moving_left
    }
}
