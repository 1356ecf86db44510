#!/usr/bin/env bash
# Make sure a headless-capable Chromium is available for the browser tests.
#
# If `chromium` is not on PATH and we are root on a machine with apt-get, install Debian's
# chromium package quietly. Otherwise print a visible notice and carry on: the browser tests
# then skip (or fail when CI=true).
set -u

if command -v chromium >/dev/null 2>&1; then
    exit 0
fi

if [ "$(id -u)" = "0" ] && command -v apt-get >/dev/null 2>&1; then
    echo "ensure_chromium: chromium not found; installing it with apt-get (quiet)..." >&2
    export DEBIAN_FRONTEND=noninteractive
    if apt-get update -qq >/dev/null \
        && apt-get install -y -qq --no-install-recommends chromium fonts-dejavu-core >/dev/null; then
        if command -v chromium >/dev/null 2>&1; then
            echo "ensure_chromium: installed $(chromium --version 2>/dev/null)" >&2
            exit 0
        fi
    fi
    echo "************************************************************************" >&2
    echo "* ensure_chromium: could not install chromium; browser tests will skip *" >&2
    echo "* (and fail when CI=true).                                             *" >&2
    echo "************************************************************************" >&2
    exit 0
fi

echo "************************************************************************" >&2
echo "* ensure_chromium: chromium is not on PATH and cannot be installed here  *" >&2
echo "* (needs root and apt-get). Browser tests will skip (fail when CI=true). *" >&2
echo "* Install it yourself, e.g.: sudo apt-get install chromium               *" >&2
echo "************************************************************************" >&2
exit 0
