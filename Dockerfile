# One image for both services (the compose file picks the command): Python 3.11 with the project installed.
FROM python:3.11-slim
WORKDIR /app
COPY pyproject.toml README.md ./
COPY backend ./backend
COPY frontend ./frontend
COPY shared_models ./shared_models
RUN pip install --no-cache-dir . \
    && python -c "from backend.ships import simulate; simulate.warm_up()"
ENV PYTHONUNBUFFERED=1
EXPOSE 8000 8080
