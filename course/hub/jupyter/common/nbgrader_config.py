"""nbgrader settings every account of the hub shares: the course and its exchange.

The exchange is laid out once by root with ``somabot course exchange ROOT --course
somabot --instructor USER`` (ROOT root's 0755, the course folder the instructor's, its
inbound sticky 1733). nbgrader's own exchange classes want ROOT writable by all and trust
what a submission folder says of itself; every account uses somabot's instead
(``somabot.grading.exchange``), which work only in that layout: collect takes a folder
only from the account it names, at the time of its files, regular files only, within
size and rate limits. SOMABOT_EXCHANGE overrides the path (the tests use a temporary one).
"""

import os

c = get_config()  # noqa: F821 - provided by traitlets when nbgrader loads this file

c.CourseDirectory.course_id = "somabot"
c.Exchange.root = os.environ.get("SOMABOT_EXCHANGE", "/srv/nbgrader/exchange")

c.ExchangeFactory.collect = "somabot.grading.exchange.StrictCollect"
c.ExchangeFactory.submit = "somabot.grading.exchange.StrictSubmit"
c.ExchangeFactory.list = "somabot.grading.exchange.StrictList"
c.ExchangeFactory.release_assignment = "somabot.grading.exchange.StrictReleaseAssignment"
c.ExchangeFactory.fetch_assignment = "somabot.grading.exchange.StrictFetchAssignment"
c.ExchangeFactory.release_feedback = "somabot.grading.exchange.StrictReleaseFeedback"
c.ExchangeFactory.fetch_feedback = "somabot.grading.exchange.StrictFetchFeedback"
