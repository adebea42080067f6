"""``gcs signing setup|off``: provision the vehicle's MAVLink 2 signing key, as MAVProxy's
``signing setup PASSPHRASE`` / ``signing remove`` and QGroundControl's signing page do.

SETUP_SIGNING has no reply in MAVLink: the command resends it every 0.5 s until the vehicle's
own frames show the change (signed with the new key, or unsigned after ``off``), then says so.
A vehicle without a key takes it from anyone; one with a key takes it only signed with that key
(``--signing-key-file``); no vehicle changes its key while armed.
"""

from __future__ import annotations

import time

from flightplan.signing import timestamp_now

from ..link.errors import LinkError
from ..link.signing import setup_signing_message
from .common import EXIT_OK, InputError
from .connect import open_link, signing_key

RESEND_S = 0.5


def cmd_signing(args) -> int:
    """Send SETUP_SIGNING (the key of ``--key-file``, or all zeros for ``off``) and wait until
    the vehicle uses it; LinkError (exit 3) if it does not within ``--timeout``."""
    if args.action == "setup":
        if not args.key_file:
            raise InputError("signing setup: --key-file PATH is required")
        new_key = signing_key(args.key_file)
    else:
        if args.key_file:
            raise InputError("signing off: takes no --key-file (give the current key with "
                             "--signing-key-file)")
        new_key = None
    with open_link(args) as link:
        signing = link.signing
        if link.state.armed:
            raise LinkError(f"vehicle {link.target_sysid} is armed: it refuses a key change "
                            "while armed")
        signing.expect_key(new_key)
        deadline = time.monotonic() + args.timeout
        while not signing.switched.is_set():
            if time.monotonic() > deadline:
                hint = ("" if signing.enabled or not signing.peer_signs else
                        "; it signs already: give its current key with --signing-key-file")
                raise LinkError(f"vehicle {link.target_sysid} did not take the new signing "
                                f"setting within {args.timeout:g} s{hint}")
            link.send(setup_signing_message(link.mav, link.target_sysid, new_key,
                                            timestamp_now()))
            signing.switched.wait(RESEND_S)
    print(f"vehicle {link.target_sysid}: signing "
          + ("on with the key of " + args.key_file if new_key is not None else "off"))
    return EXIT_OK
