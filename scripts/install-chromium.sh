#!/usr/bin/env bash
# Install the browser the report's browser test drives (crates/naive-control-cli/tests/browser.rs):
# Chromium from the Debian packages. Does nothing when a Chromium is already on the PATH or named
# by NAIVE_CONTROL_CHROMIUM.
set -euo pipefail
if [ -n "${NAIVE_CONTROL_CHROMIUM:-}" ] || command -v chromium >/dev/null 2>&1 \
    || command -v chromium-browser >/dev/null 2>&1 || command -v google-chrome >/dev/null 2>&1; then
    exit 0
fi
if ! command -v apt-get >/dev/null 2>&1; then
    echo "install-chromium: no apt-get here; install Chromium and put it on the PATH, or set NAIVE_CONTROL_CHROMIUM" >&2
    exit 1
fi
sudo=""
if [ "$(id -u)" -ne 0 ]; then
    command -v sudo >/dev/null 2>&1 || { echo "install-chromium: run as root or install sudo" >&2; exit 1; }
    sudo="sudo"
fi
echo "install-chromium: installing the Debian package chromium" >&2
export DEBIAN_FRONTEND=noninteractive
# wait for another package install (a second test run, an unattended upgrade) instead of failing
wait_lock="-o DPkg::Lock::Timeout=600"
$sudo apt-get $wait_lock install -y chromium >/dev/null 2>&1 \
    || { $sudo apt-get $wait_lock update >/dev/null && $sudo apt-get $wait_lock install -y chromium >/dev/null; }
command -v chromium >/dev/null
