"""Every phrasing the grammar reads today reads the same way: the free-text reader (nudge.text.reader) gives
the grammar's label for each of them, without consulting the encoder, and λ = 1 unless the text holds a
size word. The corpus: every label's canonical text in both domains (3609 texts), the domains' examples,
the grammar tests' phrasings, and every evaluation phrasing the grammar reads."""

import pytest

from nudge.domains import DOMAINS
from nudge.errors import InvalidInput
from nudge.text import sizes as mag
from nudge.text.reader import Reader
from nudge.text.rules import words
from training.text import phrasings

EXTRA = ("reach higher", "move up", "Lower, please", "move right", "move a bit to the left",
         "move down and to the left",
         "go higher and to the right!", "stay", "move 7 right and 3 down", "go up five", "left 2 and up 3",
         "move left", "higher, and a bit to the left", "a tiny bit up", "go a little further left then up",
         "move slightly right", "reach a little higher please", "move somewhat to the west")


class NoEncoder:
    # no word is a real word: every typo correction the rules can make is made, and still nothing changes
    is_word = staticmethod(lambda token: False)

    def read(self, phrase):
        raise AssertionError(f"the encoder was consulted for {phrase!r}, which the grammar reads")


def corpus(domain) -> list[str]:
    texts = {domain.render(label) for label in domain.all_labels()} | set(domain.examples) | set(EXTRA)
    texts |= {p.text for p in phrasings.load(domain.name)}
    readable = []
    for t in sorted(texts):
        try:
            domain.parse(t)
        except InvalidInput:
            continue
        readable.append(t)
    return readable


def has_size_word(text: str) -> bool:
    joined = f" {' '.join(words(text))} "
    return any(f" {w} " in joined for w, c in mag.SIZE_WORDS.items() if c != mag.PLAIN)


@pytest.mark.parametrize("name", sorted(DOMAINS))
def test_the_grammar_reads_every_text_as_before(name):
    d = DOMAINS[name]
    reader = Reader(d, NoEncoder())
    texts = corpus(d)
    assert len(texts) > (3600 if name == "nav2d" else 40)
    for t in texts:
        r = reader.read(t)
        assert r.label == d.parse(t), t
        assert r.path in ("grammar", "rules"), t
        if not has_size_word(t) or d.sized_moves:
            assert [lam for _, lam in r.parts] == [1.0], t


def test_without_an_encoder_unknown_words_fail_as_before():
    d = DOMAINS["reacher"]
    with pytest.raises(InvalidInput) as e:
        Reader(d, None).read("scoot xyzzy")
    assert "unknown word 'scoot'" in str(e.value) and "known words:" in str(e.value)
