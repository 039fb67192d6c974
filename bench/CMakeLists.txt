# Benchmarks come with their issues (executive latency vs cyclictest, plugin update times, ...).
