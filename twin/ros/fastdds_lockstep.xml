<?xml version="1.0" encoding="UTF-8" ?>
<!-- The lockstep twin's Fast DDS writers: a heartbeat every 5 ms instead of every 3 s, so that a step's
     messages are acknowledged within milliseconds (Ros2Server.sync waits for that before the clock). -->
<dds xmlns="http://www.eprosima.com">
  <profiles>
    <data_writer profile_name="finder_twin_lockstep_writer" is_default_profile="true">
      <times>
        <heartbeat_period><sec>0</sec><nanosec>5000000</nanosec></heartbeat_period>
      </times>
    </data_writer>
  </profiles>
</dds>
