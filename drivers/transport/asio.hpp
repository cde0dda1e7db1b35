#pragma once
// Boost.Asio 1.74 as the transport uses it. GCC 12 reports a false "potential null pointer
// dereference" inside Asio's scheduler (scheduler.ipp, compensating_work_started) wherever
// a descriptor operation is instantiated; the pragma keeps that warning on for our own code
// and off for Asio's, as the top-level build promises ("never to Asio headers"). Include
// this before any other Asio header.

#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wnull-dereference"
#endif

#include <boost/asio/basic_raw_socket.hpp>
#include <boost/asio/io_context.hpp>
#include <boost/asio/posix/stream_descriptor.hpp>
#include <boost/asio/post.hpp>
#include <boost/asio/steady_timer.hpp>

#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic pop
#endif
