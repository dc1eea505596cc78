# MCAP recorder (docs/design.md §15): profile ros2, ros2msg schemas, cdr messages, chunked with chunk
# and message indexes, rosbag2 channel metadata (offered_qos_profiles, topic_type_hash).
# `mcap_recorder --ros-args --params-file config/nodes/mcap_recorder.yaml`; the file is finalised on
# SIGINT/SIGTERM; after SIGKILL it holds what was flushed (`auv-dock recover` finalises a copy).
# Set use_sim_time: true to log in sim time (the demo).
mcap_recorder:
  ros__parameters:
    output: run.mcap              # MCAP file (format mcap, replaced) or bag directory (format bag, must not exist or be empty)
    format: mcap                  # mcap: one file | bag: rosbag2 bag directory, <output>/<name>_0.mcap + metadata.yaml
    # topics: ["/auv/odometry", "/planner/trajectory"]   # unset: every published topic except
                                  #   /rosout, /parameter_events and hidden ones
    chunk_size: 1048576           # uncompressed chunk size (bytes)
    compression: zstd             # zstd | lz4 | none
    discovery_period_s: 0.5       # graph check for new topics (s)
    queue_depth: 1000             # history depth of each subscription (messages)
    flush_period_s: 1.0           # wall time between flushes of the chunk in progress to disk (s); 0: only full chunks and latched messages
    fsync: true                   # fsync after each flush, off the executor thread (~4 ms a call): survives a power cut too
