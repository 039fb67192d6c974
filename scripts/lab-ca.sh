#!/usr/bin/env bash
# A lab's DDS Security material (docs/security.md), with openssl:
#   lab-ca.sh init DIR [DOMAINS]          identity CA, permissions CA, the signed governance
#   lab-ca.sh identity DIR NAME ROLE      a key and certificate for NAME, signed by the identity
#                                         CA, and NAME's permissions for ROLE, signed by the
#                                         permissions CA. ROLE: daemon, supervisor, operator, monitor
# Roles (what a participant may publish; every identity may read all telemetry):
#   daemon      State, Status, Event, CommandReply; reads every command topic
#   supervisor  all three command topics: swap, shadow, reset, and the operator's verbs
#   operator    rotorlab_Command (reference, parameters, timing reset) and rotorlab_Command_stop
#   monitor     rotorlab_Command_stop only: everyone may stop the rig
# DOMAINS: "MIN-MAX" of DDS domain ids the governance and permissions cover (default 0-230).
set -euo pipefail
cmd=${1:-}
dir=${2:-}
[ -n "$cmd" ] && [ -n "$dir" ] || { sed -n '2,13p' "$0"; exit 1; }
days=${LAB_CA_DAYS:-3650}

domains_xml() {
  local range=${1:-0-230}
  echo "<domains><id_range><min>${range%-*}</min><max>${range#*-}</max></id_range></domains>"
}

sign() {  # in out: S/MIME-sign an XML document with the permissions CA, as DDS Security wants
  openssl smime -sign -in "$1" -text -out "$2" -signer "$dir/permissions_ca.pem" -inkey "$dir/permissions_ca_key.pem" 2>/dev/null
}

case "$cmd" in
  init)
    range=${3:-0-230}
    mkdir -p "$dir"
    chmod 700 "$dir"
    for ca in identity permissions; do
      openssl req -x509 -newkey rsa:2048 -nodes -days "$days" -subj "/O=rotorlab lab/CN=rotorlab $ca CA" \
        -keyout "$dir/${ca}_ca_key.pem" -out "$dir/${ca}_ca.pem" 2>/dev/null
    done
    echo "$range" > "$dir/domains"
    cat > "$dir/governance.xml" <<XML
<?xml version="1.0" encoding="UTF-8"?>
<dds xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance" xsi:noNamespaceSchemaLocation="http://www.omg.org/spec/DDS-SECURITY/20170901/omg_shared_ca_governance.xsd">
  <domain_access_rules>
    <domain_rule>
      $(domains_xml "$range")
      <allow_unauthenticated_participants>false</allow_unauthenticated_participants>
      <enable_join_access_control>true</enable_join_access_control>
      <discovery_protection_kind>ENCRYPT</discovery_protection_kind>
      <liveliness_protection_kind>ENCRYPT</liveliness_protection_kind>
      <rtps_protection_kind>NONE</rtps_protection_kind>
      <topic_access_rules>
        <topic_rule>
          <topic_expression>*</topic_expression>
          <enable_discovery_protection>true</enable_discovery_protection>
          <enable_liveliness_protection>true</enable_liveliness_protection>
          <enable_read_access_control>true</enable_read_access_control>
          <enable_write_access_control>true</enable_write_access_control>
          <metadata_protection_kind>ENCRYPT</metadata_protection_kind>
          <data_protection_kind>ENCRYPT</data_protection_kind>
        </topic_rule>
      </topic_access_rules>
    </domain_rule>
  </domain_access_rules>
</dds>
XML
    sign "$dir/governance.xml" "$dir/governance.p7s"
    echo "lab-ca: CAs and governance in $dir (domains $range)"
    ;;
  identity)
    name=${3:?NAME}
    role=${4:?ROLE}
    [ -f "$dir/identity_ca.pem" ] || { echo "lab-ca: run '$0 init $dir' first" >&2; exit 1; }
    case "$role" in
      daemon) publish="rotorlab_State rotorlab_Status rotorlab_Event rotorlab_CommandReply" ;;
      supervisor) publish="rotorlab_Command rotorlab_Command_supervisor rotorlab_Command_stop" ;;
      operator) publish="rotorlab_Command rotorlab_Command_stop" ;;
      monitor) publish="rotorlab_Command_stop" ;;
      *) echo "lab-ca: unknown role '$role' (daemon, supervisor, operator, monitor)" >&2; exit 1 ;;
    esac
    out=$dir/$name
    mkdir -p "$out"
    subject="/O=rotorlab lab/OU=$role/CN=$name"
    openssl req -newkey rsa:2048 -nodes -subj "$subject" -keyout "$out/key.pem" -out "$out/req.csr" 2>/dev/null
    openssl x509 -req -in "$out/req.csr" -CA "$dir/identity_ca.pem" -CAkey "$dir/identity_ca_key.pem" -CAcreateserial -days "$days" -out "$out/cert.pem" 2>/dev/null
    rm -f "$out/req.csr"
    chmod 600 "$out/key.pem"
    # The subject as DDS Security compares it (RFC 4514 order, as openssl prints it).
    dn=$(openssl x509 -in "$out/cert.pem" -noout -subject -nameopt RFC2253 | sed 's/^subject=//')
    topics=""
    for t in $publish; do topics="$topics<topic>$t</topic>"; done
    cat > "$out/permissions.xml" <<XML
<?xml version="1.0" encoding="UTF-8"?>
<dds xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance" xsi:noNamespaceSchemaLocation="http://www.omg.org/spec/DDS-SECURITY/20170901/omg_shared_ca_permissions.xsd">
  <permissions>
    <grant name="$name">
      <subject_name>$dn</subject_name>
      <validity><not_before>2020-01-01T00:00:00</not_before><not_after>2099-12-31T23:59:59</not_after></validity>
      <allow_rule>
        $(domains_xml "$(cat "$dir/domains")")
        <publish><topics>$topics</topics></publish>
        <subscribe><topics><topic>rotorlab_*</topic></topics></subscribe>
      </allow_rule>
      <default>DENY</default>
    </grant>
  </permissions>
</dds>
XML
    sign "$out/permissions.xml" "$out/permissions.p7s"
    echo "lab-ca: $name ($role): $out/{cert.pem,key.pem,permissions.p7s}, subject $dn"
    ;;
  *) sed -n '2,13p' "$0"; exit 1 ;;
esac
