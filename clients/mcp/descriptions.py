"""What an agent reads about each tool: what it does, the units, what a refusal means, what to do next.

Kept apart from the code so the words can be read (and reviewed) as the agent sees them.
"""

UNITS = ("Units: every change is of the final position of the domain's plane point (reacher: the fingertip, "
         "nav2d: the agent), x right and y up, in the domain's display unit: reacher cm, nav2d whole cells. "
         "States are in the units of the domain's state_fields (see `info`).")

INFO = (
    "What the nudge service serves, per domain: the state layout with units and ranges (what a trajectory "
    "is), trajectory length and time step, the display unit of changes (cm, cells), one feedback step's size "
    "per direction, the tolerance a sized ask is met within, the feedback vocabulary and example texts, and "
    "the request limits. Call it first, once: the other tools' arguments are described in its terms."
)

ADJUST = (
    "Change a behaviour as feedback says, and (verify, the default) execute the result to check the change "
    "happened. Give the trajectory (a list of states, or \"example\") and exactly one of: `feedback`, text "
    "such as \"reach higher\", \"move a bit to the left\", \"move 2 cm left\"; or `ask`, a structured change "
    "{dx, dy} in the display unit (sized: met in execution within tolerance). "
    "Read `passed` (the verdict), `asked` and `realized` (the change asked for and the change that executed, "
    "in cm or cells), `read_as` (how the text was read, with its confidence) and `notes`. "
    "A refusal (a tool error) means the service could not read the text or the trajectory: its message "
    "names what it read or expected and suggests texts; rephrase with `info`'s words, or send `ask` in the "
    "display unit, which is never misread. passed false: the change did not execute as asked (the workspace "
    "limit, or too large a change): ask for less. familiarity.familiar false: the input is unlike the "
    "training behaviour, so answers are guesses. The adjusted trajectory is `trajectory` (and "
    "`verification.realized_states`/`actions`, what executed), inline or at a nudge://arrays/ URI; the "
    "Rerun recording is at `recording.uri`. " + UNITS
)

ADJUST_TURN = (
    "One turn of a conversation of corrections: like adjust, but the feedback may refer to the earlier turns "
    "(\"again\", \"a bit more\", \"2 cm more\", \"less\", \"too far, back a little\", \"undo\", \"back to "
    "the start\", \"no, I meant left\", \"the other way\", \"and 3 down\"). The first turn gives the "
    "`trajectory` (or \"example\") and no `conversation`; every later turn passes the previous answer's "
    "`conversation` string unchanged (the service keeps nothing: the whole history travels in it) and starts "
    "where the last turn left the robot. Read `turn.read_as` (how the words were read against the history), "
    "`turn.total` (the change since the start) and `passed`. A refusal that says there is nothing to refer "
    "to means the turn needs an earlier one: say the change itself (\"move 2 cm left\"). " + UNITS
)

DESCRIBE = (
    "Say in words how one behaviour differs from another: the feedback that takes `before` to `after` "
    "(\"reach higher\"), with its size (\"reach higher by about 4.8 cm\") and the measured change {dx, dy} "
    "in the display unit; send its dx and dy back as adjust's `ask` ({\"dx\": ..., \"dy\": ...}) to "
    "reproduce the change from another start. `confidence` below about "
    "0.5 means the change lies between directions. Defaults: before \"example\", after \"example_after\". "
    + UNITS
)

EXTRAPOLATE = (
    "Apply the feedback λ times for each λ in `lambdas` (0 is the behaviour itself, 1 the plain step, 2 "
    "twice as far, negative the opposite way), each decoded and, with verify, executed. Use it to see how "
    "far a direction goes before it stops working: a step with passed false has left what the model knows, "
    "or the workspace. Takes `feedback` text or `ask` as adjust does (each λ asks for λ times the ask). "
    "At most `info`'s max_lambdas values, each |λ| at most max_abs_lambda. " + UNITS
)

RECORDINGS = ("A Rerun recording (.rrd) written by the service for one call: the trajectories, the "
              "embedding and the verification. Open the bytes with `rerun FILE.rrd`.")

ARRAYS = ("A large array from an earlier answer, as JSON {\"shape\": [rows, columns], \"values\": [[...]]}; "
          "held for the last few answers only.")
