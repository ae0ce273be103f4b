<?xml version="1.0" encoding="UTF-8"?>
<!-- Fast DDS profile of the i3sa recorder process (conductor/run/recorder_process.py sets
     FASTRTPS_DEFAULT_PROFILES_FILE to this file for that process only, unless the user names a profile file).
     Fast DDS keeps at most 5000 samples per reader whatever the ROS history depth; the recorder's
     subscriptions must hold a long stall of a 1-2 kHz sensor, so its readers may keep 100,000. -->
<profiles xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">
  <data_reader profile_name="i3sa_recorder_reader" is_default_profile="true">
    <topic>
      <resourceLimitsQos>
        <max_samples>100000</max_samples>
        <max_instances>1</max_instances>
        <max_samples_per_instance>100000</max_samples_per_instance>
        <allocated_samples>1000</allocated_samples>
      </resourceLimitsQos>
    </topic>
  </data_reader>
</profiles>
