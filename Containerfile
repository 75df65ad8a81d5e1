# adof without a display, for clusters (the README's Kubernetes example): the headless
# build (`--no-default-features`: no window, no renderer) with the shipped models built in.
#   podman build -t adof -f Containerfile .     (or: docker build -f Containerfile .)
#   podman run --rm -v "$PWD/runs:/data" adof eval --options 2,4 --episodes 100 --out /data/s0
FROM docker.io/library/rust:1.95-slim-trixie AS build
# gilrs (gamepad input, also in the headless build) links against libudev.
RUN apt-get update && apt-get install -y --no-install-recommends pkg-config libudev-dev \
    && rm -rf /var/lib/apt/lists/*
WORKDIR /src
COPY . .
RUN cargo install --locked --no-default-features --path . --root /opt/adof

FROM docker.io/library/debian:trixie-slim
RUN apt-get update && apt-get install -y --no-install-recommends libudev1 \
    && rm -rf /var/lib/apt/lists/*
COPY --from=build /opt/adof/bin/adof /usr/local/bin/adof
WORKDIR /data
ENTRYPOINT ["adof"]
CMD ["--help"]
