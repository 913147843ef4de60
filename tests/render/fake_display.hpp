// A DISPLAY that points at a listening TCP socket instead of an X server, and counts the clients
// that connect to it. The headless renderer must work with such a DISPLAY and never connect: an X
// client (vtkRenderWindow::New(), XOpenDisplay, Qt's xcb) connects to 127.0.0.1:6000+N, is
// counted, and gets its connection closed, so it fails ("bad X server connection") instead of
// hanging. Used by the render tests to show that nothing on the headless path needs X, even when
// a DISPLAY is set (ctest removes DISPLAY from their environment; this puts a trap back).
#pragma once
#include <arpa/inet.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <cstdint>
#include <cstdlib>
#include <stdexcept>
#include <string>
#include <thread>

namespace packlab::testing {

class FakeDisplay {
public:
    FakeDisplay() {
        for (int n = 37; n < 200 && fd_ < 0; ++n) {
            const int fd = ::socket(AF_INET, SOCK_STREAM, 0);
            if (fd < 0) break;
            sockaddr_in a{};
            a.sin_family = AF_INET;
            a.sin_port = htons(static_cast<std::uint16_t>(6000 + n));
            a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
            if (::bind(fd, reinterpret_cast<sockaddr*>(&a), sizeof a) == 0 && ::listen(fd, 16) == 0) {
                fd_ = fd;
                display_ = "127.0.0.1:" + std::to_string(n);
            } else {
                ::close(fd);
            }
        }
        if (fd_ < 0) throw std::runtime_error("FakeDisplay: no free TCP port 6037-6199 on 127.0.0.1");
        thread_ = std::thread([this] {
            while (!stop_) {
                pollfd p{fd_, POLLIN, 0};
                if (::poll(&p, 1, 20) > 0) {
                    const int c = ::accept(fd_, nullptr, nullptr);
                    if (c >= 0) {
                        ++connections_;
                        ::close(c);
                    }
                }
            }
        });
    }
    ~FakeDisplay() {
        stop_ = true;
        thread_.join();
        ::close(fd_);
    }
    FakeDisplay(const FakeDisplay&) = delete;
    FakeDisplay& operator=(const FakeDisplay&) = delete;

    // The DISPLAY value, e.g. "127.0.0.1:37".
    const std::string& display() const { return display_; }
    // X clients that connected so far (pending ones included after a short drain).
    int connections() {
        std::this_thread::sleep_for(std::chrono::milliseconds(60));
        return connections_;
    }

private:
    int fd_ = -1;
    std::string display_;
    std::atomic<bool> stop_{false};
    std::atomic<int> connections_{0};
    std::thread thread_;
};

}  // namespace packlab::testing
