"""DDS Security for coopnav: the PKI of a fleet (deploy/security/make-pki) and each process's
vendor configuration with its identity (deploy/fleet under security.enabled).

Everything here is plain OMG DDS Security 1.1 (builtin PKI-DH, Access-Permissions,
AES-GCM-GMAC) set through vendor configuration: a <propertiesPolicy> in the Fast DDS
participant profile, a <Security> section in the Cyclone DDS domain configuration. No
coopnav C++ knows about it.
"""
import datetime
import re
import subprocess
from pathlib import Path

# Topic names: common/middleware/src/topics.cpp.
STATE = "coopnav_vehicle_state"
ROUTE = "coopnav_route"
ORDER = "coopnav_coordination_order"
ACK = "coopnav_coordination_ack"
SLOTS = "coopnav_slot_assignment"
RELEASE = "coopnav_release"
PLATOON = "coopnav_platoon"
OWNERSHIP = "coopnav_crossroad_ownership"
ALL_TOPICS = [STATE, ROUTE, ORDER, ACK, SLOTS, RELEASE, PLATOON, OWNERSHIP]

# The rules. Only infrastructure publishes orders, slot tables and ownership heartbeats;
# only vehicles publish states, routes, ACKs, releases and platoon messages; each role
# subscribes what it reads (vehicle/src/main.cpp, infrastructure/src/main.cpp,
# infrastructure/observer/src/main.cpp); the observer reads everything and writes nothing.
PUBLISH = {
    "vehicle": [STATE, ROUTE, ACK, RELEASE, PLATOON],
    "infrastructure": [ORDER, SLOTS, OWNERSHIP],
    "observer": [],
}
SUBSCRIBE = {
    "vehicle": [STATE, ROUTE, PLATOON, ORDER, SLOTS, OWNERSHIP],
    "infrastructure": [STATE, ROUTE, ACK, RELEASE, OWNERSHIP],
    "observer": ALL_TOPICS,
}

DOMAIN_MAX = 230  # Cyclone's governance parser refuses ids above 230 (the RTPS port mapping's limit)
SUBJECT_O = "coopnav"


class PkiError(Exception):
    """Making or finding the security files failed."""


def role_of(identity):
    return identity.split("-", 1)[0]


def subject(identity):
    # Only a CN: no RDN order for the vendors' subject matching to disagree on.
    return f"CN={identity}"


def openssl(*args, cwd):
    p = subprocess.run(["openssl", *args], cwd=cwd, capture_output=True, text=True)
    if p.returncode != 0:
        raise PkiError(f"openssl {args[0]} failed: {p.stderr.strip().splitlines()[-1] if p.stderr.strip() else p.returncode}")


def governance_xml():
    # One rule for every domain coopnav may use: no unauthenticated participant, discovery
    # and liveliness encrypted, every topic access-controlled and its data encrypted.
    return f"""<?xml version="1.0" encoding="UTF-8"?>
<dds xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance"
     xsi:noNamespaceSchemaLocation="http://www.omg.org/spec/DDS-SECURITY/20170901/omg_shared_ca_governance.xsd">
  <domain_access_rules>
    <domain_rule>
      <domains>
        <id_range><min>0</min><max>{DOMAIN_MAX}</max></id_range>
      </domains>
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
          <metadata_protection_kind>NONE</metadata_protection_kind>
          <data_protection_kind>ENCRYPT</data_protection_kind>
        </topic_rule>
      </topic_access_rules>
    </domain_rule>
  </domain_access_rules>
</dds>
"""


def _topics_block(kind, topics):
    if not topics:
        return ""
    names = "".join(f"\n              <topic>{t}</topic>" for t in topics)
    # Vehicle states, routes, platoon messages, orders and slot tables travel in tile_I_J
    # partitions.
    return f"""
          <{kind}>
            <topics>{names}
            </topics>
            <partitions>
              <partition>*</partition>
            </partitions>
          </{kind}>"""


def permissions_xml(identity, not_before, not_after):
    role = role_of(identity)
    return f"""<?xml version="1.0" encoding="UTF-8"?>
<dds xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance"
     xsi:noNamespaceSchemaLocation="http://www.omg.org/spec/DDS-SECURITY/20170901/omg_shared_ca_permissions.xsd">
  <permissions>
    <grant name="{identity}">
      <subject_name>{subject(identity)}</subject_name>
      <validity>
        <not_before>{not_before}</not_before>
        <not_after>{not_after}</not_after>
      </validity>
      <allow_rule>
        <domains>
          <id_range><min>0</min><max>{DOMAIN_MAX}</max></id_range>
        </domains>{_topics_block("publish", PUBLISH[role])}{_topics_block("subscribe", SUBSCRIBE[role])}
      </allow_rule>
      <default>DENY</default>
    </grant>
  </permissions>
</dds>
"""


def identities(vehicles, owners):
    return ([f"vehicle-{i}" for i in range(vehicles)] + [f"infrastructure-{j}" for j in range(owners)] +
            ["observer"])


def make_pki(folder, vehicles, owners, days=30):
    folder = Path(folder).resolve()
    folder.mkdir(parents=True, exist_ok=True)
    now = datetime.datetime.now(datetime.timezone.utc).replace(microsecond=0, tzinfo=None)
    not_before = (now - datetime.timedelta(days=1)).isoformat()
    not_after = (now + datetime.timedelta(days=days)).isoformat()
    ec = ["-newkey", "ec", "-pkeyopt", "ec_paramgen_curve:prime256v1", "-nodes"]
    openssl("req", "-x509", *ec, "-keyout", "ca.key", "-out", "ca.pem", "-days", str(days + 1),
            "-subj", f"/O={SUBJECT_O}/CN=coopnav CA", cwd=folder)
    (folder / "governance.xml").write_text(governance_xml())
    sign(folder, "governance.xml", "governance.p7s")
    ids = identities(vehicles, owners)
    for serial, ident in enumerate(ids, start=1):
        # One openssl call per certificate (req -x509 -CA, OpenSSL 3): a fleet's PKI is made
        # on a host already busy with other fleets.
        openssl("req", "-x509", *ec, "-keyout", f"{ident}.key", "-out", f"{ident}.pem",
                "-subj", f"/CN={ident}", "-CA", "ca.pem", "-CAkey", "ca.key",
                "-set_serial", str(serial), "-days", str(days),
                "-addext", "basicConstraints=critical,CA:FALSE", cwd=folder)
        (folder / f"{ident}.permissions.xml").write_text(permissions_xml(ident, not_before, not_after))
        sign(folder, f"{ident}.permissions.xml", f"{ident}.permissions.p7s")
    return ids


def sign(folder, src, dst):
    openssl("smime", "-sign", "-in", src, "-text", "-out", dst, "-signer", "ca.pem", "-inkey", "ca.key",
            cwd=folder)


def files_of(folder, identity):
    folder = Path(folder).resolve()
    return {
        "ca": folder / "ca.pem",
        "cert": folder / f"{identity}.pem",
        "key": folder / f"{identity}.key",
        "governance": folder / "governance.p7s",
        "permissions": folder / f"{identity}.permissions.p7s",
    }


def check_files(folder, identity):
    """The identity's files, or PkiError naming the first one missing or unreadable."""
    files = files_of(folder, identity)
    for what, path in files.items():
        if not path.is_file():
            raise PkiError(f"security.dir: {path} ({what} of {identity}) not found")
        try:
            path.read_bytes()
        except OSError as e:
            raise PkiError(f"security.dir: {path} ({what} of {identity}): {e.strerror}")
    return files


def fastdds_profile(xml_text, files):
    """A Fast DDS profiles file with the PKI-DH / Access-Permissions / AES-GCM-GMAC
    properties of one identity in participant profile coopnav_participant."""
    props = [
        ("dds.sec.auth.plugin", "builtin.PKI-DH"),
        ("dds.sec.auth.builtin.PKI-DH.identity_ca", f"file://{files['ca']}"),
        ("dds.sec.auth.builtin.PKI-DH.identity_certificate", f"file://{files['cert']}"),
        ("dds.sec.auth.builtin.PKI-DH.private_key", f"file://{files['key']}"),
        ("dds.sec.access.plugin", "builtin.Access-Permissions"),
        ("dds.sec.access.builtin.Access-Permissions.permissions_ca", f"file://{files['ca']}"),
        ("dds.sec.access.builtin.Access-Permissions.governance", f"file://{files['governance']}"),
        ("dds.sec.access.builtin.Access-Permissions.permissions", f"file://{files['permissions']}"),
        ("dds.sec.crypto.plugin", "builtin.AES-GCM-GMAC"),
    ]
    body = "".join(f"\n            <property><name>{n}</name><value>{v}</value></property>" for n, v in props)
    policy = f"""
        <propertiesPolicy>
          <properties>{body}
          </properties>
        </propertiesPolicy>
      </rtps>
    </participant>"""
    out, count = re.subn(r"\s*</rtps>\s*</participant>", policy, xml_text, count=1)
    if count != 1:
        raise PkiError("Fast DDS profile has no <participant><rtps> to put the security properties in")
    return out


def cyclonedds_config(xml_text, files):
    """A Cyclone DDS configuration with the dds_security_auth/ac/crypto plugins and one
    identity's files in its <Domain>."""
    section = f"""
    <Security>
      <Authentication>
        <Library path="dds_security_auth" initFunction="init_authentication" finalizeFunction="finalize_authentication"/>
        <IdentityCA>file:{files['ca']}</IdentityCA>
        <IdentityCertificate>file:{files['cert']}</IdentityCertificate>
        <PrivateKey>file:{files['key']}</PrivateKey>
      </Authentication>
      <AccessControl>
        <Library path="dds_security_ac" initFunction="init_access_control" finalizeFunction="finalize_access_control"/>
        <PermissionsCA>file:{files['ca']}</PermissionsCA>
        <Governance>file:{files['governance']}</Governance>
        <Permissions>file:{files['permissions']}</Permissions>
      </AccessControl>
      <Cryptographic>
        <Library path="dds_security_crypto" initFunction="init_crypto" finalizeFunction="finalize_crypto"/>
      </Cryptographic>
    </Security>
  </Domain>"""
    out, count = re.subn(r"\s*</Domain>", section, xml_text, count=1)
    if count != 1:
        raise PkiError("Cyclone DDS configuration has no <Domain> to put the security section in")
    return out


def _run(args, what):
    p = subprocess.run(["openssl", *args], capture_output=True)
    if p.returncode != 0:
        err = p.stderr.decode(errors="replace").strip().splitlines()
        why = err[-1] if err else f"openssl {args[0]} failed"
        # "40C7...:error:10800075:PKCS7 routines:...:../crypto/x.c:291:Verify error: ..." -> the words
        why = re.sub(r"\.\./\S+?\.c:\d+:", "", re.sub(r"^[0-9A-F]+:error:[0-9A-F]+:", "", why))
        raise PkiError(f"{what}: {why}")
    return p.stdout


def verify_files(folder, identity):
    """check_files, then with openssl: the certificate is signed by the CA, the key is the
    certificate's, governance and permissions are signed by the CA. PkiError names the file."""
    f = check_files(folder, identity)
    _run(["verify", "-CAfile", str(f["ca"]), str(f["cert"])], f"security.dir: {f['cert']} is not signed by {f['ca']}")
    cert_pub = _run(["x509", "-in", str(f["cert"]), "-noout", "-pubkey"], f"security.dir: {f['cert']} is not a certificate")
    key_pub = _run(["pkey", "-in", str(f["key"]), "-pubout"], f"security.dir: {f['key']} is not a private key")
    if cert_pub != key_pub:
        raise PkiError(f"security.dir: {f['key']} is not the key of {f['cert']}")
    for doc in ("governance", "permissions"):
        _run(["smime", "-verify", "-in", str(f[doc]), "-CAfile", str(f["ca"]), "-text", "-out", "/dev/null"],
             f"security.dir: {f[doc]} ({doc}) is not signed by {f['ca']}")
    return f
