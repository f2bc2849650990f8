<?xml version="1.0" encoding="UTF-8"?>
<!--
  The Fast DDS profile every mass_control process loads unless FASTDDS_DEFAULT_PROFILES_FILE
  or FASTRTPS_DEFAULT_PROFILES_FILE is already set (mass_control/ros/dds_profile.py).

  Reliable writers send a heartbeat every 100 ms instead of Fast DDS's default 3 s. The
  plant's and the controller's writers keep 1000 samples (mass_control/ros/qos.py); with a
  3 s heartbeat, the reader's acknowledgement of 3000 samples at once stalled the writing
  process for up to 12 ms every 3 s per writer, and those stalls were most of the realtime
  loop's missed same-step answers (docs/performance.md, "Same-step closure").
-->
<profiles xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">
  <data_writer profile_name="mass_control_writer" is_default_profile="true">
    <times>
      <heartbeatPeriod>
        <sec>0</sec>
        <nanosec>100000000</nanosec>
      </heartbeatPeriod>
    </times>
  </data_writer>
</profiles>
