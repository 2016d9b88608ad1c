# One image for every service of the rig; compose.yaml picks the command of each.
FROM python:3.11-slim-bookworm

# open3d's shared libraries: libusb, and GL/EGL (it links them even when nothing is drawn)
RUN apt-get update \
 && apt-get install -y --no-install-recommends libusb-1.0-0 libgl1 libegl1 \
 && rm -rf /var/lib/apt/lists/*

ENV PYTHONUNBUFFERED=1 \
    PIP_NO_CACHE_DIR=1 \
    PIP_DISABLE_PIP_VERSION_CHECK=1

WORKDIR /src
COPY . .
RUN pip install .
# the servo's compiled numerics, compiled once here into numba's cache rather than at every start
RUN python -c "import services.servo"

# Refuse to build from bindings that no longer match messages/*.lcm
RUN python -c "from pathlib import Path; from ait.tools.msggen import generate_python; generate_python(Path('/tmp/msgs'))" \
 && diff -r --exclude=__pycache__ /tmp/msgs/msgs ait/msgs \
 && rm -rf /tmp/msgs

# the model library is data beside the code, not installed with it
ENV AIT_MODEL_LIBRARY=/src/model_library
WORKDIR /rig
CMD ["ait", "--help"]
