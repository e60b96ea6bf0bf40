"""JSON values a hostile file puts in a header field: for the fuzz tests of every header schema."""

HOSTILE_JSON = (
    "9" * 4400,  # beyond Python's 4 300-digit int limit
    "1" + "0" * 400,  # an int that overflows a float
    "1e400",
    "NaN",
    "-Infinity",
    '"\\ud800"',  # a lone surrogate
    '"\\u001b[2J"',  # a terminal control
    "[" * 3000 + "]" * 3000,  # nested past the parser
    "null",
    "true",
    "-1",
    "0",
    "0.5",
    "5",
    '"x"',
    "[]",
    "{}",
    "[1]",
)
"""Values of every type and edge, as JSON text, each valid JSON (or JSON as Python reads it)."""
