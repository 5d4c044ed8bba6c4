# Scale-out: the same code on PostgreSQL and S3-compatible storage (MinIO).
#   JUMPLAB_ADMIN_KEY=$(openssl rand -hex 24) docker compose up --build --scale worker=4
# A worker on another machine joins with the same three URLs (database, storage, S3 endpoint)
# and the S3 credentials: see README.md, "Scale-out".

x-jumplab-env: &jumplab-env
  JUMPLAB_DATABASE_URL: postgresql+psycopg://jumplab:jumplab@postgres:5432/jumplab
  JUMPLAB_STORAGE_URL: s3://jumplab/data
  JUMPLAB_S3_ENDPOINT_URL: http://minio:9000
  JUMPLAB_ADMIN_KEY: ${JUMPLAB_ADMIN_KEY:?set JUMPLAB_ADMIN_KEY to the operator key you want}
  AWS_ACCESS_KEY_ID: jumplab
  AWS_SECRET_ACCESS_KEY: jumplab-secret
  AWS_DEFAULT_REGION: us-east-1
  NUMBA_CACHE_DIR: /var/cache/numba
  NUMBA_NUM_THREADS: "1"   # processes x numba threads <= cores

services:
  postgres:
    image: postgres:16
    environment:
      POSTGRES_USER: jumplab
      POSTGRES_PASSWORD: jumplab
      POSTGRES_DB: jumplab
    volumes:
      - pgdata:/var/lib/postgresql/data
    healthcheck:
      test: ["CMD", "pg_isready", "-U", "jumplab"]
      interval: 2s
      retries: 30

  minio:
    image: minio/minio:latest
    command: server /data --console-address :9001
    environment:
      MINIO_ROOT_USER: jumplab
      MINIO_ROOT_PASSWORD: jumplab-secret
    ports:
      - "9001:9001"
    volumes:
      - miniodata:/data
    healthcheck:
      test: ["CMD", "mc", "ready", "local"]
      interval: 2s
      retries: 30

  create-bucket:
    image: minio/mc:latest
    depends_on:
      minio:
        condition: service_healthy
    entrypoint: ["/bin/sh", "-c", "mc alias set local http://minio:9000 jumplab jumplab-secret && mc mb --ignore-existing local/jumplab"]

  migrate:
    build: .
    command: ["jumplab", "migrate"]
    environment: *jumplab-env
    depends_on:
      postgres:
        condition: service_healthy

  api:
    build: .
    command: ["jumplab", "api", "--host", "0.0.0.0", "--port", "8000"]
    environment: *jumplab-env
    ports:
      - "8000:8000"
    depends_on:
      migrate:
        condition: service_completed_successfully
      create-bucket:
        condition: service_completed_successfully

  worker:
    build: .
    command: ["jumplab", "worker"]
    environment: *jumplab-env
    stop_grace_period: 30s
    volumes:
      - numba-cache:/var/cache/numba
    depends_on:
      migrate:
        condition: service_completed_successfully
      create-bucket:
        condition: service_completed_successfully

volumes:
  pgdata:
  miniodata:
  numba-cache:
