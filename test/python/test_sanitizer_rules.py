"""Source rules the sanitizer build depends on (docs/fuzzing.md "UBSan vptr")."""

from __future__ import annotations

import re

from conftest import REPO

# lcm::LCM::subscribe(channel, &Class::method, object): LCM's member-function subscription,
# whose pointer-to-member call GCC 12 miscompiles under -fsanitize=vptr.
MEMBER_SUBSCRIBE = re.compile(r"\.subscribe\s*\([^;]*&\s*[A-Za-z_][\w:]*::\w+")


def test_no_lcm_member_function_subscriptions():
    offenders = []
    for top in ("common", "plant", "sensors", "gnc", "cas", "test"):
        for path in (REPO / top).rglob("*.[ch]pp"):
            text = path.read_text(errors="replace")
            offenders += [f"{path.relative_to(REPO)}: {m.group(0)}"
                          for m in MEMBER_SUBSCRIBE.finditer(text)]
    assert not offenders, "use lcm::LCM::subscribeFunction instead:\n" + "\n".join(offenders)


def test_the_pattern_finds_the_member_subscribe():
    assert MEMBER_SUBSCRIBE.search('bus.subscribe(".*", &Logger::on_message, &logger);')
    assert not MEMBER_SUBSCRIBE.search('bus.subscribeFunction(".*", +[](auto*) {}, &logger);')
