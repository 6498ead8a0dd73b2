// image_stage: the image stage (decode, segment, trace: vision::extract_object) of camera-sized
// colour frames against decoding the same bytes straight to grey levels (cv::IMREAD_GRAYSCALE),
// both timed in one run, medians of --runs (bench/README.md, "Image stage").
//
//   image_stage [--runs N]
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <string>
#include <vector>

#include "grasp/vision/image.h"

namespace {

using Clock = std::chrono::steady_clock;

/// A colour frame: a light, shaded table with sensor noise and one dark part (an ellipse and a
/// rectangle joined, about 60 x 40 mm at 10 px/mm).
cv::Mat frame(int width, int height) {
  cv::Mat img(height, width, CV_8UC3);
  cv::RNG rng(7);
  for (int r = 0; r < height; ++r) {
    auto* row = img.ptr<cv::Vec3b>(r);
    for (int c = 0; c < width; ++c) {
      const int base = 200 + 30 * c / width - 20 * r / height;
      const int n = static_cast<int>(rng.gaussian(3));
      row[c] = cv::Vec3b(cv::saturate_cast<uchar>(base + n), cv::saturate_cast<uchar>(base + n + 5),
                         cv::saturate_cast<uchar>(base + n - 5));
    }
  }
  const cv::Point centre(width / 2, height / 2);
  cv::ellipse(img, centre, cv::Size(300, 200), 20, 0, 360, cv::Scalar(40, 50, 60), cv::FILLED,
              cv::LINE_AA);
  cv::rectangle(img, centre + cv::Point(100, -60), centre + cv::Point(420, 60),
                cv::Scalar(40, 50, 60), cv::FILLED, cv::LINE_AA);
  return img;
}

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}

double ms_since(Clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
}

}  // namespace

int main(int argc, char** argv) {
  int runs = 7;
  for (int i = 1; i + 1 < argc; ++i) {
    if (std::strcmp(argv[i], "--runs") == 0) runs = std::max(1, std::atoi(argv[i + 1]));
  }
  grasp::vision::ImageOptions options;
  options.pixels_per_mm = 10;
  options.max_pixels = 16'000'000;
  std::printf("| frame | format | bytes | grey decode ms | image stage ms | ratio |\n");
  std::printf("|---|---|---:|---:|---:|---:|\n");
  for (const cv::Size size : {cv::Size(2592, 1944), cv::Size(4000, 3000)}) {
    const cv::Mat img = frame(size.width, size.height);
    for (const char* ext : {".jpg", ".png"}) {
      std::vector<uchar> buf;
      cv::imencode(ext, img, buf, {cv::IMWRITE_JPEG_QUALITY, 92});
      const std::string bytes(buf.begin(), buf.end());
      std::vector<double> grey, stage;
      for (int k = 0; k < runs; ++k) {
        auto t0 = Clock::now();
        const cv::Mat g = cv::imdecode(buf, cv::IMREAD_GRAYSCALE);
        grey.push_back(ms_since(t0));
        if (g.empty()) return 1;
        t0 = Clock::now();
        auto object = grasp::vision::extract_object(bytes, "", options);
        stage.push_back(ms_since(t0));
        if (!object) {
          std::fprintf(stderr, "extract_object: %s\n", object.error().detail.c_str());
          return 1;
        }
      }
      std::printf("| %.1f MP | %s | %zu | %.1f | %.1f | %.2f |\n", size.area() / 1e6, ext + 1,
                  bytes.size(), median(grey), median(stage), median(stage) / median(grey));
    }
  }
  return 0;
}
