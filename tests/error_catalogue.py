"""The error catalogue (lark's GRAMMAR_ERRORS style): one small bad program per rule of
LANGUAGE.md s.7 and per other error the checker emits, with the expected line, column and
words of the first error. ``PRELUDE`` is put before each program (it adds 7 lines), so the
line numbers below count from the snippet's own first line.

Each entry: (id, snippet, line, column, words that the message must contain).
"""

from __future__ import annotations

PRELUDE = """robot dexter
potential reach   : x -> theta     = quadratic()
potential touch   : f -> theta     = quadratic(reference = 2.0)
potential track   : q -> theta     = quadratic(reference = center)
potential saccade : theta -> theta = quadratic(reference = sampled)
program st { actions { saccade(theta, head) track(q, head) } state (saccade, track)
  policy { (_, -) => saccade (_, _) => track } goal (_, 1) limit 20 }
"""
PRELUDE_LINES = PRELUDE.count("\n")
# entries checked as whole files, without the prelude
NO_PRELUDE = {"unknown-robot"}

# A program that is clean: each catalogue entry breaks one thing in a copy of it.
OK = """program p {
    actions { reach(x, arm) touch(f, hand) }
    state (reach, touch)
    policy { (_, _) => reach }
    goal (_, 1)
}
"""

CATALOGUE: list[tuple[str, str, int, int, tuple[str, ...]]] = [
    # --- 1. syntax, expected tokens named -----------------------------------------------
    ("syntax-clause", "program p { actons { } }", 1, 13, ("expected a clause", "'}'")),
    ("syntax-character", "potential r2 : x > theta = quadratic()", 1, 18,
     ("unexpected character '>'; expected '->'",)),
    ("syntax-character-in-actions", "program p { actions { reach(x, arm); } }", 1, 36,
     ("unexpected character ';'; expected an action",)),
    ("syntax-leading-dot", "potential r3 : x -> theta = quadratic(reference = .5)", 1, 51,
     ("expected '[', a name, a number", "(a number begins with a digit: 0.5...)")),
    ("syntax-pattern", "program p { policy { X => reach } }", 1, 22, ("expected a pattern",)),
    ("syntax-action", "program p { policy { (_) => } }", 1, 29, ("expected an action",)),
    ("syntax-eof", "program p { limit 3", 1, 20, ("end of file", "'}'")),
    ("syntax-keyword-name", "potential goal : x -> theta = quadratic()", 1, 11,
     ("keyword", "cannot be a name")),
    ("syntax-spaced-call", "program p { actions { reach (x, arm) } learn qlearning() }", 1, 23,
     ("followed by a space", "reach(")),
    ("syntax-spaced-call-policy",
     "program p { actions { reach(x, arm) } state (reach)\n policy { (_) => reach (x, arm) } }",
     2, 18, ("followed by a space",)),
    ("syntax-character", "program p { limit 3 @ }", 1, 21, ("unexpected character '@'",)),
    ("syntax-string", 'import "a.cbl', 1, 8, ("unterminated string",)),
    ("syntax-mixed-list", "program p { actions { reach(x, arm) } learn qlearning() procedural tree(features = [a, 1]) }",
     1, 84, ("numbers", "names")),
    ("syntax-as-on-program", "program p { actions { st as s } learn qlearning() }", 1, 26,
     ("'as' names a primitive",)),
    ("duplicate-clause", "program p { actions { reach(x, arm) } learn qlearning()\n"
     "  limit 3 limit 4 }", 2, 11, ("two 'limit' clauses",)),
    ("duplicate-experiment-clause", "experiment e { program st trials 2 trials 3\n"
     "  stage 1 episodes { } }", 1, 36, ("two 'trials'",)),
    # --- 2. every name resolves, nearest names listed -----------------------------------
    ("unknown-potential", "program p { actions { rech(x, arm) } learn qlearning() }", 1, 23,
     ("unknown potential 'rech'", "did you mean reach")),
    ("unknown-resource", "program p { actions { reach(x, arm_middle) } learn qlearning() }",
     1, 32, ("unknown effector", "arm_middle", "did you mean")),
    ("unknown-type", "potential push : force -> theta = quadratic()", 1, 18,
     ("unknown type 'force'",)),
    ("unknown-program", "program p { actions { sacade_track } learn qlearning() }", 1, 23,
     ("unknown program 'sacade_track'",)),
    ("unknown-state", "program p { actions { reach(x, arm) } state (rech) learn qlearning() }",
     1, 46, ("unknown state item 'rech'", "did you mean reach")),
    ("unknown-feature", "program p { actions { reach(x, arm) } learn qlearning()\n"
     "  procedural tree(features = [positon]) }", 2, 31, ("unknown feature 'positon'",
                                                         "position")),
    ("unknown-scene", "experiment e { program st stage 3 episodes { scenes small_frnt } }",
     1, 53, ("unknown scene 'small_frnt'", "small_front")),
    ("unknown-only", "experiment e { program st stage 3 episodes { only arm_lft } }", 1, 51,
     ("unknown resource or class 'arm_lft'", "arm_left")),
    ("unknown-experiment-program", "experiment e { program sst stage 3 episodes { } }", 1, 24,
     ("unknown program 'sst'",)),
    ("unknown-robot", "robot dextr", 1, 7, ("unknown robot 'dextr'", "dexter")),
    ("unknown-rule-action", OK.replace("=> reach", "=> grasp"), 4, 24,
     ("unknown action 'grasp'",)),
    ("unknown-potential-kind", "potential push : x -> theta = harmonic()", 1, 31,
     ("unknown potential kind 'harmonic'", "quadratic")),
    ("unknown-potential-param", "potential push : x -> theta = quadratic(gain = 2)", 1, 41,
     ("takes reference", "'gain'")),
    ("bad-reference-name", "potential push : x -> theta = quadratic(reference = centre)", 1, 53,
     ("reference takes", "did you mean center")),
    ("bad-reference-dim", "potential push : x -> theta = quadratic(reference = [1, 2])", 1, 53,
     ("2 components", "has 3")),
    ("unknown-learner", OK.replace("policy { (_, _) => reach }", "learn qlern()"), 4, 11,
     ("unknown learner 'qlern'", "qlearning")),
    ("unknown-learn-param", OK.replace("policy { (_, _) => reach }", "learn qlearning(beta = 1)"),
     4, 21, ("takes alpha, gamma or epsilon", "'beta'")),
    ("unknown-procedural", OK.replace("goal (_, 1)", "goal (_, 1) procedural forest()"), 5, 28,
     ("unknown procedural model 'forest'", "tree")),
    ("procedural-needs-features", OK.replace("goal (_, 1)", "goal (_, 1) procedural tree()"),
     5, 28, ("needs features",)),
    ("procedural-param", OK.replace("goal (_, 1)",
                                    "goal (_, 1) procedural tree(features = [volume], "
                                    "max_depth = 0)"), 5, 66, ("max_depth", "positive whole")),
    ("procedural-pruning", OK.replace("goal (_, 1)",
                                      "goal (_, 1) procedural tree(features = [volume], "
                                      "ccp_alpha = -0.1)"), 5, 66, ("ccp_alpha", "number >= 0")),
    # --- 3. CIT/COT ----------------------------------------------------------------------
    ("cit", "program p { actions { reach(q_sat, arm) } learn qlearning() }", 1, 29,
     ("reach takes a feedback signal (a sensor) of type x", "'q_sat' is of type q")),
    ("cot-role", "program p { actions { reach(x, x_sat) } learn qlearning() }", 1, 32,
     ("'x_sat' is a sensor", "second argument")),
    ("sensor-role", "program p { actions { reach(arm_left, arm) } learn qlearning() }", 1, 29,
     ("'arm_left' is an effector", "first argument")),
    ("class-role", "program p { actions { touch(hand, hand) } learn qlearning() }", 1, 29,
     ("class 'hand' is not a class of sensors",)),
    ("arity", "program p { actions { reach(x) } learn qlearning() }", 1, 23,
     ("takes 2 arguments", "not 1")),
    # --- 4. <| joins controllers, one potential once ------------------------------------
    ("compose-program", "program p { actions { st <| reach(x, arm) } learn qlearning() }", 1, 23,
     ("joins controllers only", "'st' is a program")),
    ("compose-twice", "program p { actions { reach(x, arm_left) <| reach(x, arm_right) }\n"
     "  learn qlearning() }", 1, 45, ("potential 'reach' occurs twice",)),
    ("compose-bare-potential", "program p { actions { touch(f, hand) <| reach }\n"
     " learn qlearning() }", 1, 41, ("write each controller as a call",)),
    # --- 5. patterns, state, policy actions ---------------------------------------------
    ("pattern-arity", OK.replace("(_, _) => reach", "(_) => reach"), 4, 14,
     ("pattern has 1 positions", "has 2")),
    ("pattern-symbol", OK.replace("goal (_, 1)", "goal (_, left)"), 5, 14,
     ("'left' cannot stand for a predicate", "X, -, 0, 1 or _")),
    ("pattern-feature-value", OK.replace("state (reach, touch)", "state (reach, locale)")
     .replace("goal (_, 1)", "goal (_, up)"), 5, 14,
     ("'up' cannot stand for feature locale", "left, right or _")),
    ("pattern-number", OK.replace("goal (_, 1)", "goal (_, 2)"), 5, 14,
     ("'2' cannot stand for a predicate",)),
    ("pattern-no-state", "program p { actions { reach(x, arm) } learn qlearning() goal (1) }",
     1, 62, ("declares no state",)),
    ("state-not-in-actions", OK.replace("state (reach, touch)", "state (reach, track)"), 3, 19,
     ("state item 'track' does not occur in actions",)),
    ("state-continuous", OK.replace("state (reach, touch)", "state (reach, volume)"), 3, 19,
     ("continuous feature",)),
    ("state-twice", OK.replace("state (reach, touch)", "state (reach, reach)"), 3, 19,
     ("twice in the state",)),
    ("rule-not-listed", OK.replace("(_, _) => reach", "(_, _) => track(q, head)"), 4, 24,
     ("'track(q, head)' is not in actions; listed: reach(x, arm), touch(f, hand)",)),
    ("rule-misspelt", OK.replace("(_, _) => reach", "(_, _) => tuch(f, hand)"), 4, 24,
     ("'tuch(f, hand)' is not in actions; did you mean touch(f, hand)?",)),
    ("rule-composite-not-listed", OK.replace("(_, _) => reach",
                                             "(_, _) => touch(f, hand) <| reach(x, arm)"), 4, 24,
     ("is not in actions",)),
    ("rule-ambiguous", "program p { actions { reach(x, arm_left) reach(x, arm_right) }\n"
     "  state (reach) policy { (_) => reach } }", 2, 33,
     ("'reach' is ambiguous", "reach(x, arm_left)", "reach(x, arm_right)")),
    ("rule-potential-not-alone", "program p { actions { touch(f, hand) <| reach(x, arm) }\n"
     "  state (reach) policy { (_) => reach } }", 2, 33, ("does not denote a listed action",)),
    ("rule-alias-mismatch", "program p { actions { reach(x_sat, arm_left) as rl }\n"
     "  state (rl) policy { (_) => reach(x_sat, arm_left) as other } }", 2, 56,
     ("'as other' is not given",)),
    ("action-listed-twice", "program p { actions { reach(x, arm) reach(x, arm) }\n"
     "  learn qlearning() }", 1, 37, ("listed twice",)),
    ("action-potential-bare", "program p { actions { reach } learn qlearning() }", 1, 23,
     ("'reach' is a potential", "reach(x, theta)")),
    ("call-a-program", "program p { actions { st(q, head) } learn qlearning() }", 1, 23,
     ("'st' is a program",)),
    ("alias-taken", "program p { actions { reach(x_sat, arm_left) as touch }\n"
     "  learn qlearning() }", 1, 49, ("'touch' is already a potential",)),
    ("alias-twice", "program p { actions { reach(x_sat, arm_left) as r\n"
     "  reach(x_sat, arm_right) as r } learn qlearning() }", 2, 30,
     ("already names another controller",)),
    # --- 6. no cycles ------------------------------------------------------------------
    ("cycle-self", "program p { actions { p } learn qlearning() }", 1, 23,
     ("program 'p' runs itself: p -> p",)),
    ("cycle", "program a { actions { b } learn qlearning() }\n"
     "program b { actions { a } learn qlearning() }", 2, 23,
     ("program 'a' runs itself: a -> b -> a",)),
    # --- 7. coupled resources agree -----------------------------------------------------
    ("coupled", "program p { actions { touch(f_hand_left, hand_right) } learn qlearning() }",
     1, 29, ("'f_hand_left' belongs to hand_left", "hand_right")),
    ("coupled-class", "program p { actions { touch(f_hand_left, arm) } learn qlearning() }",
     1, 29, ("belongs to hand_left",)),
    # --- 8. numbers in range ------------------------------------------------------------
    ("alpha-range", OK.replace("policy { (_, _) => reach }", "learn qlearning(alpha = 1.5)"), 4,
     29, ("alpha is a number from 0 to 1",)),
    ("gamma-range", OK.replace("policy { (_, _) => reach }", "learn qlearning(gamma = -0.1)"), 4,
     29, ("gamma is a number from 0 to 1",)),
    ("epsilon-range", OK.replace("policy { (_, _) => reach }", "learn qlearning(epsilon = 2)"),
     4, 31, ("epsilon is a number from 0 to 1",)),
    ("limit-zero", OK.replace("goal (_, 1)", "goal (_, 1) limit 0"), 5, 23,
     ("limit is a positive whole number",)),
    ("limit-fraction", OK.replace("goal (_, 1)", "goal (_, 1) limit 2.5"), 5, 23,
     ("limit is a positive whole number",)),
    ("limit-huge", OK.replace("goal (_, 1)", "goal (_, 1) limit 12345678901234567"), 5, 23,
     ("limit is a positive whole number", "at most 2^53")),
    ("number-out-of-range", OK.replace("goal (_, 1)", "goal (_, 1) reward 1e400 at (_, 1)"), 5, 24,
     ("number 1e400 is out of range",)),
    ("trials-zero", "experiment e { program st trials 0 stage 3 episodes { } }", 1, 34,
     ("trials is a positive whole number",)),
    ("episodes-zero", "experiment e { program st stage 0 episodes { } }", 1, 33,
     ("episodes is a positive whole number",)),
    # --- references the robot's types have ------------------------------------------------
    ("center-on-x", "potential rc : x -> theta = quadratic(reference = center)", 1, 51,
     ("type x has no reference 'center' on robot dexter",)),
    ("sampled-on-x", "potential sx : x -> theta = quadratic(reference = sampled)", 1, 51,
     ("reference = sampled draws configurations", "the CIT must be theta, not x")),
    # --- programs, declarations, experiments ----------------------------------------------
    ("learns-with-no-actions", "program q { actions { } state () learn qlearning() }", 1, 9,
     ("learns, but its 'actions' list none",)),
    ("needs-policy-or-learn", "program p { actions { reach(x, arm) } }", 1, 9,
     ("needs a 'policy' or a 'learn' clause",)),
    ("duplicate-potential", "potential reach : x -> theta = quadratic()", 1, 11,
     ("potential 'reach' is already declared",)),
    ("duplicate-program", "program st { actions { reach(x, arm) } learn qlearning() }", 1, 9,
     ("program 'st' is already declared",)),
    ("program-named-as-potential", "program reach { actions { st } learn qlearning() }", 1, 9,
     ("'reach' is already a potential",)),
    ("duplicate-experiment", "experiment e { program st stage 1 episodes { } }\n"
     "experiment e { program st stage 1 episodes { } }", 2, 12,
     ("experiment 'e' is already declared",)),
    ("experiment-no-program", "experiment e { stage 1 episodes { } }", 1, 12,
     ("names no program",)),
    ("experiment-no-stage", "experiment e { program st }", 1, 12, ("has no stage",)),
    ("scene-twice", "experiment e { program st stage 3 episodes { scenes small_front "
     "small_front } }", 1, 65, ("listed twice",)),
    ("second-robot-line", "robot dexter", 1, 1, ("names its robot once",)),
    ("import-missing", 'import "nowhere.cbl"', 1, 8, ("cannot import", "no such file")),
]
