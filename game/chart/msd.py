"""MSD (``#KEY:value:...;``) parameters in one linear pass, exactly as ``msdparser.parse_msd`` reads them.

``parse_msd(string=..., ignore_stray_text=True)`` (escapes on, as ``simfile`` calls it) gives the same components
for every input (a test holds it to msdparser on random text), but in one ``re.findall`` and one loop over the
tokens: msdparser copies the rest of the current line for every token, which makes a line of many tokens
quadratic and an ordinary simfile cost ~1 ms. The rules, as its lexer and parser have them:

* tokens, the first pattern that matches: a run of text without ``\\ / : ; #``, ``#``, ``:``, ``;``, a
  backslash and the character after it, ``//`` up to the line's end (a comment), a lone ``/``;
* ``#`` starts a parameter outside one; inside, it is text unless the last text token ended a line, where it
  ends the parameter missing its ``;`` and starts the next; ``:`` starts the next component and ``;`` ends the
  parameter, inside one only; an escape gives the escaped character inside (outside it is text);
* text outside a parameter is dropped; a comment is dropped anywhere; the input may end inside a parameter;
* a backslash as the input's last character fails as msdparser's lexer does (``AssertionError``).
"""

from __future__ import annotations

import re
from collections.abc import Iterator

__all__ = ["Parameter", "parse_parameters", "parameter_components"]

# A whole ``#KEY:VALUE;`` with nothing special inside (most tags), else one token.
_TOKEN = re.compile(r"(#([^\\/:;#]*):([^\\/:;#]*);)|([^\\/:;#]+|[#:;]|\\.|//[^\r\n]*|/)", re.DOTALL)


def parameter_components(text: str) -> Iterator[tuple[str, ...]]:
    """Each parameter of ``text`` as its tuple of components (key first)."""
    tokens = _TOKEN.findall(text)
    # Only a lone backslash at the very end matches nothing (every other character starts some token).
    if text.endswith("\\") and sum(len(whole) + len(token) for whole, _, _, token in tokens) != len(text):
        raise AssertionError(f"no regex matches {text[-1:]!r}")
    parts: list[str] | None = None  # the pieces of the current component; None outside a parameter
    done: list[str] = []  # the finished components of the current parameter
    last_text = ""
    for whole, key, value, token in tokens:
        if whole:  # '#', the key's text, ':', the value's text, ';'
            if parts is None or last_text[-1:] in ("\r", "\n"):
                if parts is not None:
                    done.append("".join(parts))
                    yield tuple(done)
                yield key, value
            else:  # the '#' is text of the parameter it is in; ':' and ';' then end that one
                parts.append("#" + key)
                done.append("".join(parts))
                yield (*done, value)
                last_text = "#"
            done, parts = [], None
            last_text = value or key or last_text
            continue
        first = token[0]
        if first == "#":
            if parts is None or last_text[-1:] in ("\r", "\n"):
                if parts is not None:
                    done.append("".join(parts))
                    yield tuple(done)
                done, parts = [], []
                continue
            parts.append(token)
            last_text = token
        elif first == ":":
            if parts is None:
                last_text = token
            else:
                done.append("".join(parts))
                parts = []
        elif first == ";":
            if parts is None:
                last_text = token
            else:
                done.append("".join(parts))
                yield tuple(done)
                done, parts = [], None
        elif first == "\\":
            if parts is None:
                last_text = token
            else:
                parts.append(token[1])
        elif first == "/" and token.startswith("//"):
            continue  # a comment, inside a parameter or not
        else:
            if parts is not None:
                parts.append(token)
            last_text = token
    if parts is not None:
        done.append("".join(parts))
        yield tuple(done)


class Parameter(tuple):
    """One parameter's components, read as msdparser's ``MSDParameter`` is (``key``, ``value``, ``components``)."""

    __slots__ = ()

    @property
    def components(self) -> tuple[str, ...]:
        return self

    @property
    def key(self) -> str:
        return self[0]

    @property
    def value(self) -> str | None:
        return self[1] if len(self) > 1 else None


def parse_parameters(text: str) -> Iterator[Parameter]:
    """``parameter_components`` as parameters ``simfile`` parses from (msdparser's ``MSDParameter`` interface)."""
    return map(Parameter, parameter_components(text))
