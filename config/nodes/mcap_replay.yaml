# MCAP replay: publishes a recording's topics with their original timing (recorded CDR bytes,
# recorded types and QoS: latched topics transient local). `mcap_replay --ros-args --params-file
# config/nodes/mcap_replay.yaml -p input:=run.mcap`; exits when every message is out. Reads
# unfinalised and damaged files as far as they are readable.
mcap_replay:
  ros__parameters:
    input: run.mcap               # recording to replay (MCAP file or bag directory)
    rate: 1.0                     # speed factor (2.0 = twice as fast)
    # topics: ["/auv/usbl_fix", "/auv/odometry"]   # unset: every recorded topic
    publish_clock: true           # /clock from the recording's log times (the recorded /clock is not replayed)
    clock_period_s: 0.1           # longest recording-time gap between two /clock messages (s)
    start_paused: false           # true: wait for start() (in-process use)
    start_delay_s: 1.0            # shortest wall time before the start, for discovery (s)
    # wait_for_topics: ["/auv/usbl_fix"]   # these need a matched subscriber before the start
    wait_for_graph: true          # wait until every replayed topic (and /clock) matched each subscription the graph lists
    match_settle_s: 0.5           # wait this long after the last match before the start: best-effort subscribers drop what comes before their side matched (s)
    wait_timeout_s: 10.0          # longest wall time before the start; then a warning names what is unmatched (s)
    queue_depth: 100              # history depth of the publishers of recorded streams (latched topics: 1)
