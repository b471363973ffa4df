#!/usr/bin/env bash
# Make sure Mesa's EGL/GL libraries (headless OpenGL) are present.
# As root on Debian they are installed with apt-get; otherwise we say what to install.
set -euo pipefail
missing=()
for lib in libEGL.so.1 libGL.so.1 libEGL_mesa.so.0; do
    ldconfig -p 2>/dev/null | grep -q "$lib" || missing+=("$lib")
done
[ -e /usr/lib/x86_64-linux-gnu/dri/swrast_dri.so ] || [ -e /usr/lib/aarch64-linux-gnu/dri/swrast_dri.so ] \
    || ls /usr/lib/*/dri/swrast_dri.so >/dev/null 2>&1 || missing+=("swrast_dri.so")
[ ${#missing[@]} -eq 0 ] && exit 0
packages="libegl1 libgl1 libegl-mesa0 libgl1-mesa-dri libgles2"
if [ "$(id -u)" = 0 ] && command -v apt-get >/dev/null; then
    echo "Installing Mesa EGL/GL (${missing[*]} missing): $packages"
    DEBIAN_FRONTEND=noninteractive apt-get update -qq
    DEBIAN_FRONTEND=noninteractive apt-get install -y -qq $packages >/dev/null
else
    echo "Missing OpenGL libraries: ${missing[*]}."
    echo "Install Mesa's EGL and GL drivers, e.g. on Debian/Ubuntu: sudo apt-get install $packages"
fi
