"""Jobs: the durable queue (queue.py), the API's view of it (service.py) and its routes (router.py)."""
