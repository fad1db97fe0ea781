<?xml version="1.0" encoding="UTF-8"?>
<!-- Fast DDS profile for a vehicle on a real network (DDS_NET_PROF 1, or dds_bridge start -x).
     The bridge loads this file and creates its participant from the profile named below by name,
     so everything here applies (DESIGN.md section 3: loopback-only stays the default).
     Adapt it to the vehicle: restrict the interfaces (interfaceWhiteList), or list the companion
     as a static peer and drop multicast discovery (initialPeersList) on networks that block it. -->
<dds xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">
  <profiles>
    <transport_descriptors>
      <transport_descriptor>
        <transport_id>omnindt_udp</transport_id>
        <type>UDPv4</type>
        <!-- <interfaceWhiteList><address>192.168.10.2</address></interfaceWhiteList> -->
        <non_blocking_send>true</non_blocking_send>
      </transport_descriptor>
      <transport_descriptor>
        <transport_id>omnindt_shm</transport_id>
        <type>SHM</type>
      </transport_descriptor>
    </transport_descriptors>
    <participant profile_name="omnindt_network">
      <rtps>
        <name>omnindt_vehicle</name>
        <useBuiltinTransports>false</useBuiltinTransports>
        <userTransports>
          <transport_id>omnindt_udp</transport_id>
          <transport_id>omnindt_shm</transport_id>
        </userTransports>
        <!-- A companion at a fixed address (with or instead of multicast discovery):
        <builtin>
          <initialPeersList>
            <locator><udpv4><address>192.168.10.3</address></udpv4></locator>
          </initialPeersList>
        </builtin>
        -->
      </rtps>
    </participant>
  </profiles>
</dds>
