# One image for every service of the rig; compose.yaml picks the command of each.
#
# Needs BuildKit (for the CA secret below): `scripts/containers build` finds a client that has it
# and builds with the host's network (there is no Docker bridge on the rig's machines):
#
#     DOCKER_BUILDKIT=1 docker build --network host --build-arg BASE=ait-base:bookworm \
#         --secret id=ca_bundle,src=/etc/ssl/certs/ca-certificates.crt -t ait-rig .
#
# BASE is any Debian bookworm root: debian:bookworm-slim where a registry can be reached, else the
# one scripts/containers makes with debootstrap and `docker import` (ait-base:bookworm). Python is
# Debian's 3.11, the project in a venv (bookworm's own Python is externally managed).
# The secret ca_bundle, when given, is the CA bundle pip trusts (a TLS-intercepting proxy's CA); it
# is mounted for the one step that downloads and is left in no layer. See docs/containers.md.
ARG BASE=debian:bookworm-slim
FROM ${BASE}

# python3-venv: the venv; libglib2.0-0: liblcm; libgomp1: numba's OpenMP pool; open3d's shared
# libraries: libusb, and GL/EGL/X11 (it links them even when nothing is drawn). Nothing in the rig
# draws with GL (the camera renders with PyBullet's TinyRenderer), so the Mesa drivers that libGL's
# packages pull in, and the LLVM they are built on, are not unpacked (about 200 MB)
RUN printf '%s\n' 'path-exclude /usr/lib/*/dri/*' 'path-exclude /usr/lib/*/libLLVM-*' \
        'path-exclude /usr/lib/*/libz3.so*' 'path-exclude /usr/lib/*/libicu*' \
        > /etc/dpkg/dpkg.cfg.d/ait-no-gl-drivers \
 && apt-get update \
 && DEBIAN_FRONTEND=noninteractive apt-get install -y --no-install-recommends \
        python3 python3-venv libglib2.0-0 libgomp1 libusb-1.0-0 libgl1 libegl1 \
 && rm -rf /var/lib/apt/lists/* /var/cache/apt/*.bin

ENV VIRTUAL_ENV=/opt/venv \
    PATH=/opt/venv/bin:$PATH \
    PYTHONUNBUFFERED=1 \
    PIP_NO_CACHE_DIR=1 \
    PIP_DISABLE_PIP_VERSION_CHECK=1
RUN python3 -m venv /opt/venv

# The dependencies, from pyproject.toml alone, so that a change to the code reuses this layer;
# without pybullet's example models (pybullet_data, 140 MB: the rig has its own model library)
WORKDIR /src
COPY pyproject.toml ./
RUN --mount=type=secret,id=ca_bundle \
    set -e; \
    if [ -s /run/secrets/ca_bundle ]; then set -- --cert /run/secrets/ca_bundle; fi; \
    python -c "import tomllib; p = tomllib.load(open('pyproject.toml', 'rb')); \
print(*p['build-system']['requires'], *p['project']['dependencies'], sep='\n')" > /tmp/requirements.txt; \
    pip install "$@" -r /tmp/requirements.txt; \
    rm -rf /tmp/requirements.txt /opt/venv/lib/python3.11/site-packages/pybullet_data

# The project, editable: the code finds the model library beside it (/src/model_library) and numba
# keeps its compiled caches next to the code it imports
COPY README.md ./
COPY messages messages
COPY model_library model_library
COPY ait ait
COPY services services
RUN pip install --no-deps --no-build-isolation -e . \
 && rm -rf build

# the servo's compiled numerics, compiled once here into numba's cache rather than at every start
# (from / so that the installed code is what is imported, as when a service starts)
RUN cd / && python -c "import services.servo"

# Refuse to build from bindings that no longer match messages/*.lcm
RUN python -c "from pathlib import Path; from ait.tools.msggen import generate_python; generate_python(Path('/tmp/msgs'))" \
 && diff -r --exclude=__pycache__ /tmp/msgs/msgs ait/msgs \
 && rm -rf /tmp/msgs

ENV AIT_MODEL_LIBRARY=/src/model_library
WORKDIR /rig
CMD ["ait", "--help"]
