"""Zenoh's own protection for a run: TLS with client certificates (mTLS) and access control.

On top of the frames' HMAC (:mod:`uvms.runtime.auth`), where Zenoh is the transport:

- **TLS** (``tls/HOST:PORT`` endpoints): the links are encrypted, and each side shows a
  certificate signed by the run's CA (``mTLS``); a peer without one is not connected at all.
- **Access control** (``access_control``, default deny): a node's certificate names its role
  (CN ``uvms-NODE``); each topic may be published only by its publishers and subscribed only
  by its subscribers (:data:`PUBLISHERS`, :data:`uvms.runtime.topics.SUBSCRIPTIONS`), so a
  vehicle's certificate cannot put ``arm_cmd`` and the tool's can put only ``reset``.

:func:`write_tls` makes the material of a run in a folder with the ``openssl`` command: a CA
(EC P-256, valid 7 days), and for each node and the tool a key (mode 0600) and a certificate
for the hosts of the endpoints. The CA's key is deleted once the certificates are signed.
"""

from __future__ import annotations

import ipaddress
import json
import os
import shutil
import subprocess
from pathlib import Path

from uvms.runtime.topics import SUBSCRIPTIONS, TOPICS

__all__ = ["PUBLISHERS", "ROLES", "write_tls", "tls_inserts", "openssl_available"]

ROLES = ("plant", "arm", "vehicle", "tool")
_NODES = ("plant", "arm", "vehicle")
PUBLISHERS = {
    "state": ("plant",), "joint_state": ("plant",), "wrench": ("plant",), "odom": ("plant",),
    "arm_cmd": ("arm",), "vehicle_cmd": ("vehicle",), "contact": ("arm",),
    "heartbeat": _NODES, "fault": _NODES, "reset": ("tool",),
}  # fmt: skip


def openssl_available() -> bool:
    return shutil.which("openssl") is not None


def _run(args: list[str]) -> None:
    p = subprocess.run(["openssl", *args], capture_output=True, text=True)
    if p.returncode != 0:
        raise ValueError(f"openssl {args[0]}: {p.stderr.strip().splitlines()[-1:]}")


def write_tls(folder: Path, hosts: set[str]) -> Path:
    """The run's CA certificate, and a key and certificate per role, in ``folder`` (made
    mode 0700); ``hosts``: the endpoints' hosts (IPs or names) the certificates are for."""
    if not openssl_available():
        raise ValueError("zenoh TLS: the openssl command is not found")
    folder.mkdir(parents=True, exist_ok=True)
    os.chmod(folder, 0o700)
    ca_key, ca = folder / "ca.key", folder / "ca.pem"
    ec = ["-newkey", "ec", "-pkeyopt", "ec_paramgen_curve:P-256", "-nodes"]
    _run(["req", "-x509", *ec, "-keyout", str(ca_key), "-out", str(ca), "-days", "7",
          "-subj", "/CN=uvms-run-ca"])  # fmt: skip
    alt = []
    for h in sorted(hosts | {"127.0.0.1", "localhost"}):
        try:
            ipaddress.ip_address(h)
            alt.append(f"IP:{h}")
        except ValueError:
            alt.append(f"DNS:{h}")
    ext = folder / "cert.ext"
    ext.write_text(
        f"subjectAltName={','.join(alt)}\nbasicConstraints=CA:FALSE\n"
        "keyUsage=digitalSignature\nextendedKeyUsage=serverAuth,clientAuth\n"
    )
    for role in ROLES:
        key, csr, pem = folder / f"{role}.key", folder / f"{role}.csr", folder / f"{role}.pem"
        _run(["req", *ec, "-keyout", str(key), "-out", str(csr), "-subj", f"/CN=uvms-{role}"])
        os.chmod(key, 0o600)
        _run(["x509", "-req", "-in", str(csr), "-CA", str(ca), "-CAkey", str(ca_key),
              "-CAcreateserial", "-out", str(pem), "-days", "7", "-extfile", str(ext)])  # fmt: skip
        csr.unlink()
    ca_key.unlink()  # nobody signs anything more for this run
    for p in (ext, folder / "ca.srl"):
        p.unlink(missing_ok=True)
    return folder


def _acl() -> dict:
    subs = {t: tuple(n for n in ROLES if t in SUBSCRIPTIONS.get(n, ()) and n != "tool")
            for t in TOPICS}  # fmt: skip
    rules, policies = [], []
    for t in TOPICS:
        for kind, msg in (("put", "put"), ("sub", "declare_subscriber")):
            for flow in ("ingress", "egress"):
                # a put comes in from a publisher and goes out to a subscriber; a subscription
                # comes in from a subscriber and goes out to a publisher
                who = PUBLISHERS[t] if (kind == "put") == (flow == "ingress") else subs[t]
                if not who:
                    continue
                rid = f"{kind}-{flow}-{t}"
                rules.append({"id": rid, "messages": [msg], "flows": [flow],
                              "permission": "allow", "key_exprs": [f"uvms/{t}"]})  # fmt: skip
                policies.append({"id": f"p-{rid}", "rules": [rid], "subjects": list(who)})
    return {
        "enabled": True, "default_permission": "deny", "rules": rules,
        "subjects": [{"id": r, "cert_common_names": [f"uvms-{r}"]} for r in ROLES],
        "policies": policies,
    }  # fmt: skip


def tls_inserts(role: str, folder: str | Path) -> dict[str, str]:
    """The Zenoh configuration entries (path -> JSON5 text) for ``role`` with the material
    in ``folder``: TLS with client certificates, and the access control."""
    f = Path(folder)
    for name in ("ca.pem", f"{role}.key", f"{role}.pem"):
        if not (f / name).exists():
            raise ValueError(f"runtime.tls_dir: {f / name}: missing")
    tls = {
        "root_ca_certificate": str(f / "ca.pem"),
        "listen_private_key": str(f / f"{role}.key"), "listen_certificate": str(f / f"{role}.pem"),
        "connect_private_key": str(f / f"{role}.key"),
        "connect_certificate": str(f / f"{role}.pem"),
        "enable_mtls": True, "verify_name_on_connect": False,
    }  # fmt: skip
    return {"transport/link/tls": json.dumps(tls), "access_control": json.dumps(_acl())}
