"""``--host``: refuse a MeshCat address that is not one of this machine's, at once."""

from __future__ import annotations

import ipaddress
import re
import socket
import threading

from hic.exceptions import InvalidParameter

HOST_RESOLVE_TIMEOUT_S = 2.0
"""Longest wait for a ``--host`` name to resolve before it is refused [s]."""

_HOST_LABEL = re.compile(r"(?!-)[A-Za-z0-9-]{1,63}(?<!-)")


def _resolve(host: str) -> list[tuple[int, tuple[object, ...]]] | None:
    """``host``'s (family, socket address) pairs, or None if it does not resolve in time."""
    found: list[list[tuple[int, tuple[object, ...]]]] = []

    def lookup() -> None:
        try:
            infos = socket.getaddrinfo(host, 0, type=socket.SOCK_STREAM)
        except (OSError, UnicodeError):
            return
        found.append([(int(info[0]), tuple(info[4])) for info in infos])

    worker = threading.Thread(target=lookup, daemon=True)  # a slow resolver is left behind
    worker.start()
    worker.join(HOST_RESOLVE_TIMEOUT_S)
    return found[0] if found and found[0] else None


def check_host(host: str, flag: str = "--host") -> None:
    """Refuse a MeshCat ``--host`` that is not an address of this machine, at once.

    Accepted: an IP address (IPv4 or IPv6, ``0.0.0.0`` or ``""`` for every
    interface) or a host name (letters, digits, ``-``, ``.``) that resolves
    within :data:`HOST_RESOLVE_TIMEOUT_S`, and to which a socket can be
    bound here. Without this, a bad address shows only after the server's
    start-up timeout, as a busy port.

    Raises:
        InvalidParameter: Naming ``flag``.
    """
    expected = (
        "an IP address or host name of this machine (127.0.0.1, localhost, 0.0.0.0 for "
        "every interface)"
    )
    if host == "":
        host = "0.0.0.0"
    try:
        ipaddress.ip_address(host.split("%", 1)[0])
    except ValueError:
        if re.fullmatch(r"[0-9.]+", host):
            raise InvalidParameter(
                flag, expected, f"{host!r}, not an IPv4 address (four numbers 0-255)"
            ) from None
        labels = host[:-1].split(".") if host.endswith(".") else host.split(".")
        if len(host) > 253 or not all(_HOST_LABEL.fullmatch(label) for label in labels):
            raise InvalidParameter(
                flag, expected, f"{host!r}, neither an IP address nor a valid host name"
            ) from None
        addresses = _resolve(host)
        if addresses is None:
            raise InvalidParameter(
                flag,
                expected,
                f"{host!r}, which does not resolve (within {HOST_RESOLVE_TIMEOUT_S:g} s)",
            ) from None
    else:
        infos = socket.getaddrinfo(host, 0, type=socket.SOCK_STREAM, flags=socket.AI_NUMERICHOST)
        addresses = [(int(info[0]), tuple(info[4])) for info in infos]
    reason = "no address"
    for family, address in addresses:
        try:
            with socket.socket(family, socket.SOCK_STREAM) as probe:
                probe.bind(address)
            return
        except OSError as err:
            reason = err.strerror or str(err)
    raise InvalidParameter(
        flag, expected, f"{host!r}, not an address of this machine (bind: {reason})"
    )
