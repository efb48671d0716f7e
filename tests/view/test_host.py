"""The viewer's host is checked before its server starts (issue 22, item 6: an address not on
this machine, or a name with a space, waited forever)."""

from __future__ import annotations

import time

import pytest

from leglab.errors import LeglabError
from leglab.view.server import _check_host, _url_host

from ..cli_helpers import run


@pytest.mark.parametrize(("host", "words"), [
    ("192.0.2.1", "not an address of this machine"),     # TEST-NET-1: never this machine's
    ("not a host", "expected an address of this machine"),
    ("", "expected an address of this machine"),
])
def test_a_host_not_on_this_machine_is_refused_at_once(host, words):
    t = time.monotonic()
    with pytest.raises(LeglabError, match=words):
        _check_host(host)
    assert time.monotonic() - t < 5


def test_every_address_is_served_with_a_warning_and_a_url_that_opens():
    assert _check_host("127.0.0.1") == ("127.0.0.1", "")
    host, warning = _check_host("0.0.0.0")
    assert "reachable from the network" in warning
    assert _url_host("0.0.0.0") == "127.0.0.1" and _url_host("::") == "[::1]" and _url_host("::1") == "[::1]"


def test_view_with_a_foreign_host_is_one_line(capsys):
    code, _, err = run(capsys, "view", "jansen", "--host", "192.0.2.1")
    assert code == 2 and len(err.strip().splitlines()) == 1 and "not an address of this machine" in err
