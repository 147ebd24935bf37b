#!/bin/sh
# Makes the Python environment of the examples, target/py-venv, from the pinned
# requirements.txt, if it is missing or older than them; prints its path. The tests that fly
# a Python controller call this, so `cargo test` on a fresh machine needs only python3.
set -eu
root=$(cd "$(dirname "$0")/../.." && pwd)
venv="$root/target/py-venv"
requirements="$root/examples/python/requirements.txt"
stamp="$venv/.requirements.txt"
if [ ! -x "$venv/bin/python3" ] || ! cmp -s "$requirements" "$stamp"; then
    rm -rf "$venv"
    python3 -m venv "$venv" >&2
    "$venv/bin/pip" install --quiet --disable-pip-version-check -r "$requirements" >&2
    cp "$requirements" "$stamp"
fi
echo "$venv"
