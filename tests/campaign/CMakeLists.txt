# The campaign's statistics, job list, resume rules and aggregation (fake run folders, no netpen run).
netpen_add_test(test_campaign SOURCES test_stats.cpp test_jobs.cpp test_aggregate.cpp DEPS netpen::campaign)
