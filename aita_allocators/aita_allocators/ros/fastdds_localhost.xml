<?xml version="1.0" encoding="UTF-8"?>
<!--
  Loopback-only Fast DDS profile of the AITA platform: DDS traffic never leaves this host.
  Builtin transports are off; only shared memory and UDPv4 restricted to 127.0.0.1 are used,
  discovery starts from the 127.0.0.1 peer, and participants announce themselves every 0.5 s so
  processes that start late are discovered quickly. User data gets no default UDP locator, so
  processes on this host talk over shared memory: with UDP-only user traffic a 100-robot step's
  burst (100 gossip inboxes of ~3 KB) overflowed the socket buffers and every step waited for
  reliable repairs (2.4 steps/s; 13.9 with shared memory).
-->
<dds xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">
  <profiles>
    <transport_descriptors>
      <transport_descriptor>
        <transport_id>aita_shm</transport_id>
        <type>SHM</type>
      </transport_descriptor>
      <transport_descriptor>
        <transport_id>aita_udp_loopback</transport_id>
        <type>UDPv4</type>
        <interfaceWhiteList>
          <address>127.0.0.1</address>
        </interfaceWhiteList>
      </transport_descriptor>
    </transport_descriptors>
    <participant profile_name="aita_localhost" is_default_profile="true">
      <rtps>
        <userTransports>
          <transport_id>aita_shm</transport_id>
          <transport_id>aita_udp_loopback</transport_id>
        </userTransports>
        <useBuiltinTransports>false</useBuiltinTransports>
        <builtin>
          <discovery_config>
            <leaseDuration>
              <sec>10</sec>
            </leaseDuration>
            <leaseAnnouncement>
              <sec>0</sec>
              <nanosec>500000000</nanosec>
            </leaseAnnouncement>
          </discovery_config>
          <metatrafficUnicastLocatorList>
            <locator>
              <udpv4>
                <address>127.0.0.1</address>
              </udpv4>
            </locator>
          </metatrafficUnicastLocatorList>
          <initialPeersList>
            <locator>
              <udpv4>
                <address>127.0.0.1</address>
              </udpv4>
            </locator>
          </initialPeersList>
        </builtin>
      </rtps>
    </participant>
  </profiles>
</dds>
