# A container image with the holdfast binary and the bundled configuration and data, for
# running capability and campaign shards on a cluster (deploy/kubernetes/). Build from the
# repository root:  docker build -f deploy/Dockerfile -t holdfast:0.1.0 .
# The toolchain: at least the workspace's rust-version, which is at least every locked
# dependency's (launcher/tests/deploy.rs checks both); --locked builds exactly Cargo.lock.
FROM rust:1.95-bookworm AS build
WORKDIR /src
COPY . .
RUN cargo build --release --locked -p holdfast

FROM debian:bookworm-slim
COPY --from=build /src/target/release/holdfast /usr/local/bin/holdfast
# The default paths (config/..., data/...) are relative to the working directory.
COPY --from=build /src/config /opt/holdfast/config
COPY --from=build /src/data /opt/holdfast/data
WORKDIR /opt/holdfast
ENTRYPOINT ["holdfast"]
