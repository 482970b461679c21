<?xml version="1.0" encoding="UTF-8" ?>
<!-- The only participant profile drcmpc uses: UDPv4 on 127.0.0.1 and nothing else. The built-in
     default would announce itself by multicast on every interface of the machine; here the
     built-in transports are off, the one transport is whitelisted to loopback, and discovery is
     unicast to 127.0.0.1 (initial peers expand to the well-known ports of participants 0..3 of
     the domain, so the service, started first, is always among them). -->
<dds xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">
  <profiles>
    <transport_descriptors>
      <transport_descriptor>
        <transport_id>drcmpc_loopback_udp</transport_id>
        <type>UDPv4</type>
        <interfaceWhiteList>
          <address>127.0.0.1</address>
        </interfaceWhiteList>
      </transport_descriptor>
    </transport_descriptors>
    <participant profile_name="drcmpc_loopback" is_default_profile="true">
      <rtps>
        <userTransports>
          <transport_id>drcmpc_loopback_udp</transport_id>
        </userTransports>
        <useBuiltinTransports>false</useBuiltinTransports>
        <defaultUnicastLocatorList>
          <locator>
            <udpv4>
              <address>127.0.0.1</address>
            </udpv4>
          </locator>
        </defaultUnicastLocatorList>
        <builtin>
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
