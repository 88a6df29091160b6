"""Table 1 from a `label --dataset` directory with DuckDB or Spark, checked against `report`.

The queries are the README's examples: per team and skill (and per team over all skills), the
uses, the successes (the pass or shot got off), the uses under possession threat P at the start
and, of those, the kicks that reached a teammate or scored. They must equal the rows of
`ssl-skills report DIR --by team --format json`.

Usage: dataset_queries.py duckdb|spark DATASET REPORT.json [PART.json...]. With PART reports
(one per writer's input), also checks that the dataset's report is exactly their sum: the
parallel writers lost and duplicated nothing.
"""

import json
import sys
from collections import Counter

# DuckDB: reads every part file, `team` and `match` from the directory names.
DUCKDB_QUERY = """
SELECT team, coalesce(maneuver, 'overall') AS skill,
       count(*) AS uses,
       count(*) FILTER (WHERE "end" = 'kick' AND kick_target IN ('pass', 'shot')) AS successes,
       count(*) FILTER (WHERE threat_at_start) AS threat_uses,
       count(*) FILTER (WHERE threat_at_start AND pass_outcome IN ('completed', 'goal'))
           AS threat_pass_completed
FROM read_parquet('{dataset}/**/*.parquet', hive_partitioning = true, hive_types_autocast = false)
GROUP BY GROUPING SETS ((team, maneuver), (team))
"""


def duckdb_rows(dataset):
    import duckdb

    query = DUCKDB_QUERY.format(dataset=dataset.replace("'", "''"))
    return duckdb.sql(query).fetchall()


def spark_rows(dataset):
    from pyspark.sql import SparkSession, functions as F

    spark = (
        SparkSession.builder.master("local[2]")
        .appName("ssl-skills dataset check")
        .config("spark.ui.enabled", "false")
        # Partition values are names (a match may be called `2024`): keep them strings.
        .config("spark.sql.sources.partitionColumnTypeInference.enabled", "false")
        .getOrCreate()
    )
    spark.sparkContext.setLogLevel("ERROR")
    try:
        possessions = spark.read.parquet(dataset)
        success = (F.col("end") == "kick") & F.col("kick_target").isin("pass", "shot")
        threat = F.col("threat_at_start")
        reached = threat & F.col("pass_outcome").isin("completed", "goal")
        count_if = lambda condition: F.sum(F.when(condition, 1).otherwise(0))
        table = (
            possessions.rollup("team", "maneuver")
            .agg(
                F.count("*").alias("uses"),
                count_if(success).alias("successes"),
                count_if(threat).alias("threat_uses"),
                count_if(reached).alias("threat_pass_completed"),
            )
            .where(F.col("team").isNotNull())
            .withColumn("skill", F.coalesce(F.col("maneuver"), F.lit("overall")))
            .select("team", "skill", "uses", "successes", "threat_uses", "threat_pass_completed")
        )
        return [tuple(row) for row in table.collect()]
    finally:
        spark.stop()


def report_rows(path):
    """(team, skill) → counts of a `report --by team --format json`, rows with uses only."""
    with open(path) as f:
        rows = json.load(f)
    return {
        (r["team"], r["skill"]): (r["uses"], r["successes"], r["threat_uses"], r["threat_pass_completed"])
        for r in rows
        if r["uses"] > 0
    }


def main():
    engine, dataset, report_path, *parts = sys.argv[1:]
    rows = {"duckdb": duckdb_rows, "spark": spark_rows}[engine](dataset)
    ours = {(team, skill): tuple(int(v) for v in counts) for team, skill, *counts in rows}
    report = report_rows(report_path)
    if ours != report:
        missing = sorted(set(report) - set(ours))
        extra = sorted(set(ours) - set(report))
        differ = sorted(k for k in set(ours) & set(report) if ours[k] != report[k])
        sys.exit(
            f"check-datasets: {engine} disagrees with report: missing {missing}, extra {extra}, "
            f"different {[(k, ours[k], report[k]) for k in differ]}"
        )
    if parts:
        total = Counter()
        for part in parts:
            for key, counts in report_rows(part).items():
                for i, v in enumerate(counts):
                    total[key + (i,)] += v
        summed = {
            key: tuple(total[key + (i,)] for i in range(4))
            for key in {k[:2] for k in total}
        }
        if summed != report:
            sys.exit(f"check-datasets: the dataset is not the sum of its writers' inputs")
    possessions = sum(c[0] for (team, skill), c in report.items() if skill == "overall")
    teams = len({team for team, _ in report})
    print(f"{engine}: {possessions} possessions of {teams} teams, same as report")


if __name__ == "__main__":
    main()
